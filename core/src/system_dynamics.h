// Internal: a validated SystemModel in the form the system engines use (Eigen matrices,
// the forcing as a sum of complex exponentials), and the decomposition of one region's
// linear motion that the exact engine evaluates in closed form (docs/systems.md,
// "The exact system engine").
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gearrattle/system.h"

namespace gearrattle::core::internal {

using Complexd = std::complex<double>;

// The state of one element: below its lower stop (in contact there), between, above its
// upper stop. A region is one state per element, packed 2 bits each.
enum class ElementState : std::uint8_t { kFree = 0, kUpper = 1, kLower = 2 };
using RegionKey = std::uint32_t;

inline ElementState StateOf(RegionKey key, int element) {
  return static_cast<ElementState>((key >> (2 * element)) & 3u);
}
inline RegionKey WithState(RegionKey key, int element, ElementState state) {
  const RegionKey shift = 2u * static_cast<RegionKey>(element);
  return (key & ~(3u << shift)) | (static_cast<RegionKey>(state) << shift);
}

// f(t) = sum of amplitude e^(rate t) over the terms: the mean (rate 0) and each harmonic
// A sin(n w t + phi) as the conjugate pair A e^(i phi) / 2i at +i n w and its conjugate at
// -i n w. The sum is real.
struct ForcingTerm {
  Complexd rate;
  Eigen::VectorXcd amplitude;
};

struct SystemElement {
  std::string name;
  Eigen::VectorXd direction;
  double upper = std::numeric_limits<double>::infinity();
  double lower = -std::numeric_limits<double>::infinity();
  double stiffness = 0.0;
  double damping = 0.0;
  bool has_upper() const { return std::isfinite(upper); }
  bool has_lower() const { return std::isfinite(lower); }
};

class RegionDecomposition;

class SystemDynamics {
 public:
  explicit SystemDynamics(const SystemModel& model);  // the model must be valid

  int size() const { return n_; }
  double omega() const { return omega_; }
  double period() const { return period_; }
  const Eigen::MatrixXd& mass() const { return mass_; }
  const Eigen::MatrixXd& stiffness() const { return stiffness_; }
  const Eigen::MatrixXd& damping() const { return damping_; }
  const Eigen::MatrixXd& inverse_mass() const { return inverse_mass_; }
  const std::vector<SystemElement>& elements() const { return elements_; }
  const std::vector<ForcingTerm>& forcing() const { return forcing_; }
  const std::vector<std::string>& coordinates() const { return coordinates_; }
  // The fastest rate of the forcing (its highest harmonic), rad/s.
  double highest_forcing_rate() const { return highest_rate_; }

  // f at time t (real).
  Eigen::VectorXd Force(double t) const;
  // The region a state is in: each element by its gap, and exactly on a stop by the
  // direction its gap moves (into contact when it moves outward).
  RegionKey RegionOf(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  // K_R, C_R, d_R of a region.
  Eigen::MatrixXd RegionStiffness(RegionKey key) const;
  Eigen::MatrixXd RegionDamping(RegionKey key) const;
  Eigen::VectorXd RegionOffsetForce(RegionKey key) const;
  // The decomposition of a region's motion, built on first use and kept; null when the
  // region cannot be diagonalised reliably (failure() of the returned... see below).
  const RegionDecomposition& Region(RegionKey key) const;

 private:
  int n_ = 0;
  double omega_ = 0.0, period_ = 0.0, highest_rate_ = 0.0;
  Eigen::MatrixXd mass_, stiffness_, damping_, inverse_mass_;
  std::vector<SystemElement> elements_;
  std::vector<ForcingTerm> forcing_;
  std::vector<std::string> coordinates_;
  mutable std::map<RegionKey, std::unique_ptr<RegionDecomposition>> regions_;
};

// One region's motion, split (docs/systems.md) into free undamped directions Z (r of
// them: q = Z a + W b with Z^T M W = 0, a'' = (Z^T M Z)^-1 Z^T f) and the rest, whose
// first-order matrix A_W = V Lambda V^-1 is diagonalised.
class RegionDecomposition {
 public:
  RegionDecomposition(const SystemDynamics& dynamics, RegionKey key);

  RegionKey key() const { return key_; }
  // Empty when the region is usable; otherwise why not (a mode that cannot be
  // diagonalised reliably: a critically damped mode, two coinciding modes).
  const std::string& failure() const { return failure_; }

  int free_directions() const { return r_; }  // r
  int modes() const { return m_; }            // 2 (N - r)
  const Eigen::MatrixXd& Z() const { return z_; }
  const Eigen::MatrixXd& W() const { return w_; }
  // [a; b] = T^-1 q with T = [Z W].
  const Eigen::MatrixXd& SplitOf() const { return split_; }
  const Eigen::VectorXcd& eigenvalues() const { return lambda_; }
  const Eigen::MatrixXcd& V() const { return v_; }
  const Eigen::MatrixXcd& V_inverse() const { return v_inverse_; }
  // Per forcing term (the dynamics' terms; the mean's also carries d_R): its modal
  // amplitude V^-1 [0; M_W^-1 W^T F] and its free-direction acceleration (Z^T M Z)^-1 Z^T F.
  const std::vector<Eigen::VectorXcd>& modal_forcing() const { return modal_forcing_; }
  const std::vector<Eigen::VectorXcd>& free_forcing() const { return free_forcing_; }
  // trace(M^-1 C_R): the rate at which this region shrinks phase-space volume.
  double damping_trace() const { return damping_trace_; }

 private:
  RegionKey key_;
  std::string failure_;
  int r_ = 0, m_ = 0;
  Eigen::MatrixXd z_, w_, split_;
  Eigen::VectorXcd lambda_;
  Eigen::MatrixXcd v_, v_inverse_;
  std::vector<Eigen::VectorXcd> modal_forcing_, free_forcing_;
  double damping_trace_ = 0.0;
};

// A direction that no stiffness, damping or element reaches while the mean force pushes
// along it, as text ("[0.7071, -0.7071]"); nullopt when there is none. Used by
// ValidateSystem on a model whose fields are otherwise valid.
std::optional<std::string> UnrestrainedDriftDirection(const SystemModel& model);

}  // namespace gearrattle::core::internal

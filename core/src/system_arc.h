// Internal: the motion of a system on one arc (one region, from a start state at tau0 of
// the period) in closed form, and what the switch search needs of it: any linear
// functional c^T q (a gap, a coordinate) with its derivatives at a point, and bounds on
// its higher derivatives over a piece of the arc (docs/systems.md).
//
// With the region's split q = Z a + W b and modes eta = V^-1 [b; b']:
//   eta_k(s) = e^(lambda_k s) eta_k(0) + sum_tau G_tau,k e^(mu_tau tau0) E(lambda_k, mu_tau, s),
//   E(lambda, mu, s) = int_0^s e^(lambda (s - u)) e^(mu u) du = s e^(lambda s) phi_1((mu - lambda) s),
//   a(s) = a(0) + a'(0) s + sum_tau R_tau e^(mu_tau tau0) s^2 phi_2(mu_tau s),
// G the region's modal forcing and R its free-direction forcing. E stays exact when
// mu = lambda (resonance, and the zero eigenvalue under a constant force: secular
// growth) and on short arcs.
#pragma once

#include <array>
#include <Eigen/Dense>
#include <vector>

#include "system_dynamics.h"

namespace gearrattle::core::internal {

// Everything at one time s of the arc: the modal amplitudes and the free coordinates
// with their first three derivatives. Positions and velocities are kept as increments
// from the arc's start (delta_eta = eta(s) - eta(0), delta_a, delta_a_rate), so that the
// state is q(0) plus increments: exactly the start state at s = 0, and never the start
// state reconstructed through V V^-1 (which rounds to cond(V) ulps).
struct ArcPoint {
  double s = 0.0;
  Eigen::VectorXcd delta_eta;
  std::array<Eigen::VectorXcd, 4> eta;  // eta and its first three derivatives
  Eigen::VectorXd delta_a, delta_a_rate;
  std::array<Eigen::VectorXd, 4> a;     // a'' and a''' in [2] and [3] ([0] and [1] unused)
  Eigen::VectorXcd e_mu;                // e^(mu s) per forcing term
};

// c^T q on an arc, with what its bounds need: its coefficients on the modes and the free
// directions, its value and rate at the start, and per forcing term the amplitude of its
// forced response.
struct ArcFunctional {
  Eigen::RowVectorXcd modal;       // c^T W V_b
  Eigen::RowVectorXd modal_abs;    // |modal|, for the bounds
  Eigen::RowVectorXcd modal_rate;  // c^T W V_v (the rows of V for b')
  Eigen::RowVectorXd free;         // c^T Z
  double value0 = 0.0, rate0 = 0.0;  // c^T q(0), c^T q'(0)
  std::vector<double> forced;  // |forced response amplitude| per term (non-resonant modes)
  std::vector<double> free_forced;  // |c^T Z R_tau| per term
};

class SystemArc {
 public:
  // The region must be usable (RegionDecomposition::failure() empty).
  SystemArc(const SystemDynamics& dynamics, const RegionDecomposition& region, double tau0,
            const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);

  // The point at s, written into `p`: its vectors keep their storage when they already
  // have the arc's sizes, so that a caller reusing points allocates nothing (malloc and
  // free were a fifth of the engine's time with a fresh point per evaluation).
  void At(double s, ArcPoint* p) const;
  ArcPoint At(double s) const {
    ArcPoint p;
    At(s, &p);
    return p;
  }
  // q, v and q'' at a point.
  Eigen::VectorXd Displacement(const ArcPoint& p) const;
  Eigen::VectorXd Velocity(const ArcPoint& p) const;
  Eigen::VectorXd Acceleration(const ArcPoint& p) const;

  ArcFunctional Functional(const Eigen::VectorXd& c) const;
  // The n-th derivative (0..3) of a functional at a point.
  double Value(const ArcFunctional& f, const ArcPoint& p, int n) const;
  // A bound on |d^n/ds^n f| over [p.s, p.s + h] (n = 2, 3, 4). Every mode has Re lambda
  // <= 0 (the region is passive) and every forcing rate is imaginary or zero, which the
  // bounds use.
  double DerivativeBound(const ArcFunctional& f, const ArcPoint& p, int n, double h) const;

  // exp(A_R s) in (q, v) coordinates: the state-transition matrix of the arc up to s.
  Eigen::MatrixXd Transition(double s) const;

  double tau0() const { return tau0_; }
  const RegionDecomposition& region() const { return region_; }

 private:
  bool Resonant(int k, std::size_t term) const;

  const RegionDecomposition& region_;
  double tau0_;
  int n_, r_, m_;
  Eigen::VectorXcd eta0_;
  Eigen::VectorXd q0_, v0_, a0_, a0_rate_;
  // Per forcing term: its rate, and G and R with the phase e^(mu tau0) of the arc's start.
  std::vector<Complexd> rates_;
  std::vector<Eigen::VectorXcd> modal_;
  std::vector<Eigen::VectorXcd> free_;
  Eigen::MatrixXcd v_rows_;  // the first N - r rows of V (b), then the last (b')
  // What the derivative bounds use at every call, constant over the arc: |lambda_k|,
  // |mu_t|, |G_tk|, 1 / (mu_t - lambda_k) (0 where they are equal) and whether mode k grows
  // secularly (lambda_k = 0, or resonant with a term that drives it).
  Eigen::VectorXd lambda_abs_;
  std::vector<double> rate_abs_;
  std::vector<Eigen::VectorXd> modal_abs_;
  std::vector<Eigen::VectorXcd> inverse_gap_;
  std::vector<bool> secular_;
  // Per mode, the earlier mode it is the conjugate of (-1: computed itself); per forcing
  // term, likewise.
  std::vector<int> conjugate_of_, term_conjugate_of_;
};

}  // namespace gearrattle::core::internal

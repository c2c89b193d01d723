// Internal: the metrics of one steady orbit of a system (k forcing periods) from what a
// system propagator reports, for both engines: extrema (of q and q') from the turning points, the
// integrals (RMS, order spectrum, powers) by the propagators' Gauss-Legendre rule on the
// closed-form (or dense-output) arcs, contacts from the switches, and the monodromy.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "gearrattle/system_steady_state.h"
#include "system_propagator.h"

namespace gearrattle::core::internal {

// M <- S M and M <- Phi M kept as m e^(log_scale), m's largest entry 1.
struct ScaledMatrix {
  Eigen::MatrixXd m;
  double log_scale = 0.0;
  explicit ScaledMatrix(int size = 0) : m(Eigen::MatrixXd::Identity(size, size)) {}
  void PreMultiply(const Eigen::MatrixXd& left);
};

// The tangent map of the periods it observes (arcs and saltations), nothing else.
class SystemTangentObserver final : public SystemObserver {
 public:
  explicit SystemTangentObserver(int size) : map_(size) {}
  bool WantsTangent() const override { return true; }
  void OnTransition(const Eigen::MatrixXd& transition) override { map_.PreMultiply(transition); }
  void OnSaltation(const Eigen::MatrixXd& saltation) override { map_.PreMultiply(saltation); }
  const ScaledMatrix& map() const { return map_; }

 private:
  ScaledMatrix map_;
};

// The multipliers of a monodromy, largest modulus first.
SystemFloquet AnalyzeSystemMonodromy(const ScaledMatrix& monodromy, bool grazing);

class SystemOrbitObserver final : public SystemObserver {
 public:
  // rate_extrema: find the coordinates' rate extrema (SystemSteadyOptions::rate_extrema).
  SystemOrbitObserver(const SystemDynamics& dynamics, double duration, double length_scale,
                      bool rate_extrema = false);

  void OnArc(RegionKey region, double t_begin, double t_end, const Eigen::VectorXd& q_end,
             const Eigen::VectorXd& v_end) override;
  void OnSwitch(double t, int element, ElementState before, ElementState after,
                double gap_rate) override;
  bool WantsTurningPoints() const override { return true; }
  void OnTurningPoint(double t, int index, double value, bool is_maximum) override;
  bool WantsRateTurningPoints() const override { return rate_extrema_; }
  void OnRateTurningPoint(double t, int coordinate, double rate) override;
  bool WantsTangent() const override { return true; }
  void OnTransition(const Eigen::MatrixXd& transition) override { monodromy_.PreMultiply(transition); }
  void OnSaltation(const Eigen::MatrixXd& saltation) override { monodromy_.PreMultiply(saltation); }
  bool WantsQuadrature() const override { return true; }
  void OnQuadratureNode(RegionKey region, double tau, double weight, const Eigen::VectorXd& q,
                        const Eigen::VectorXd& v) override;

  // The start of the orbit (an extremum may sit there).
  void Start(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  // Fills the metrics (coordinates, clearances, powers, grazing margin) of `result`.
  void Finish(SystemSteadyResult* result) const;
  const ScaledMatrix& monodromy() const { return monodromy_; }
  double grazing_margin() const { return grazing_margin_; }

 private:
  void Consider(const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  const SystemDynamics& dynamics_;
  const double duration_;
  const int n_, elements_;
  const bool rate_extrema_;
  bool have_extremes_ = false;
  Eigen::VectorXd max_, min_, rate_max_, rate_min_;
  Eigen::VectorXd square_integral_, velocity_square_integral_;
  Eigen::MatrixXcd fourier_integral_;  // N x 9: int q e^(-i k w tau)
  double input_work_ = 0.0, dissipated_ = 0.0;
  std::vector<double> element_dissipated_, time_upper_, time_lower_, impact_v2_, impact_vmax_;
  std::vector<int> entries_upper_, entries_lower_;
  double grazing_margin_;
  ScaledMatrix monodromy_;
};

// k periods from `phase` (its state the orbit's start, at tau = 0), observed: the metrics
// of `result` (coordinates, clearances, powers, grazing margin) and, when `floquet`, its
// multipliers; with `strobes`, the state at the end of each period appended to it (the
// last is the orbit's end). Leaves `phase` at the orbit's end; on anything but kCompleted
// `result` is untouched.
RunOutcome DescribeSystemOrbit(SystemPropagator* propagator, double length_scale, int k,
                               SystemPhaseState* phase, bool floquet,
                               const CancellationToken* cancel, SystemSteadyResult* result,
                               std::vector<std::vector<double>>* strobes = nullptr,
                               bool rate_extrema = false);

}  // namespace gearrattle::core::internal

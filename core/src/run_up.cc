#include "run_up.h"

#include <cmath>
#include <vector>

#include "cvode_integrator.h"

namespace gearrattle::core::internal {
namespace {

class RunUpOde final : public OdeSystem {
 public:
  RunUpOde(const Model& model, double f0, double f1, double t_end)
      : model_(model), f0_(f0), rate_((f1 - f0) / t_end) {}

  void set_region(Region region) { region_ = region; }
  Region region() const { return region_; }

  double Theta(double t) const { return 2.0 * M_PI * (f0_ * t + 0.5 * rate_ * t * t); }
  double Force(double t) const {
    const double theta = Theta(t);
    double force = model_.mean_force_n + model_.force_amplitude_n * std::sin(theta + model_.phase_rad);
    for (const ForceHarmonic& h : model_.harmonics) {
      force += h.amplitude_n * std::sin(h.order * theta / model_.forcing_cycles + h.phase_rad);
    }
    return force;
  }
  double Acceleration(double t, double x, double v) const {
    const double b = model_.half_backlash_m;
    double mesh = model_.DampingIn(region_) * v;
    if (region_ == Region::kDrivingContact) mesh += model_.stiffness_n_per_m * (x - b);
    if (region_ == Region::kDrivenContact) mesh += model_.stiffness_n_per_m * (x + b);
    return (Force(t) - mesh) / model_.mass_kg;
  }

  void RightHandSide(double t, const double* y, double* y_dot) const override {
    y_dot[0] = y[1];
    y_dot[1] = Acceleration(t, y[0], y[1]);
  }
  bool RootFunctions(double t, const double* y, double* g, int /*count*/) const override {
    if (!std::isfinite(t)) return false;
    g[0] = y[0] - model_.half_backlash_m;
    g[1] = y[0] + model_.half_backlash_m;
    return true;
  }
  void Jacobian(double /*t*/, const double* /*y*/, double* j) const override {
    const double k = region_ == Region::kFreeFlight ? 0.0 : model_.stiffness_n_per_m;
    j[0] = 0.0;
    j[1] = -k / model_.mass_kg;
    j[2] = 1.0;
    j[3] = -model_.DampingIn(region_) / model_.mass_kg;
  }

 private:
  const Model& model_;
  double f0_, rate_;
  Region region_ = Region::kFreeFlight;
};

// The region entered at a boundary crossed with velocity v (into contact when moving
// outward, into free flight when moving inward).
Region RegionAfter(Region before, double x, double v) {
  if (before != Region::kFreeFlight) return Region::kFreeFlight;
  if (x > 0.0) return v >= 0.0 ? Region::kDrivingContact : Region::kFreeFlight;
  return v <= 0.0 ? Region::kDrivenContact : Region::kFreeFlight;
}

}  // namespace

RunUpOutcome IntegrateRunUp(const Model& model, const SimulationOptions& options,
                            PropagationObserver* observer, const CancellationToken* cancel) {
  RunUpOutcome out;
  out.statistics.segments = 0;
  const double t_end = options.t_end_s;
  RunUpOde ode(model, model.omega_rad_s / (2.0 * M_PI), *options.ramp_to_frequency_hz, t_end);
  ode.set_region(InitialRegion(model, options.initial_state, model.phase_rad));
  const double b = model.half_backlash_m;
  const std::vector<double> atol = {options.solver.cvode.absolute_tolerance_m,
                                    options.solver.cvode.absolute_tolerance_m * model.NaturalFrequency()};
  CvodeIntegrator cvode(&ode, 2, options.solver.cvode, atol);
  double y[2] = {options.initial_state.x_m, options.initial_state.v_m_s};
  double t = 0.0;
  const auto sample = [&](double at, const double* state) {
    observer->OnSample(MakeSample(model, at, ode.region(), state[0], state[1],
                                  ode.Acceleration(at, state[0], state[1])));
  };
  const auto fail = [&](RunOutcome outcome, std::string message) {
    out.outcome = outcome;
    out.message = std::move(message);
    out.t_reached_s = t;
    out.final_state = {y[0], y[1]};
    return out;
  };
  if (!cvode.ready() || !cvode.UseRootCount(2) || !cvode.Restart(t, t_end, y)) {
    return fail(RunOutcome::kSolverFailure, "CVODE: " + cvode.failure());
  }
  // A step bound as the CVODE propagator's, per forcing period at the higher frequency.
  const double fastest = std::max(model.omega_rad_s / (2.0 * M_PI), *options.ramp_to_frequency_hz);
  const double allowed_steps =
      static_cast<double>(options.solver.cvode.max_steps_per_period) * (t_end * fastest + 1.0);
  std::int64_t steps = 0;
  while (t < t_end) {
    if (IsCancelled(cancel)) return fail(RunOutcome::kCancelled, "cancelled by the caller");
    double reached = t;
    double state[2];
    const CvodeIntegrator::StepResult step = cvode.Step(t_end, &reached, state);
    if (step == CvodeIntegrator::StepResult::kFailure || ++steps > allowed_steps) {
      return fail(RunOutcome::kSolverFailure, "CVODE: " + (step == CvodeIntegrator::StepResult::kFailure
                                                               ? cvode.failure()
                                                               : std::string("too many steps")));
    }
    for (double at = observer->NextSampleTime(); at < reached; at = observer->NextSampleTime()) {
      double dense[2];
      if (!cvode.Interpolate(std::max(at, t), dense)) return fail(RunOutcome::kSolverFailure, cvode.failure());
      sample(at, dense);
    }
    t = reached;
    y[0] = state[0];
    y[1] = state[1];
    if (step != CvodeIntegrator::StepResult::kRoot) continue;
    // A boundary: put x on it, switch the region, report the event and restart.
    const Region before = ode.region();
    y[0] = std::abs(y[0] - b) < std::abs(y[0] + b) ? b : -b;
    const Region after = RegionAfter(before, y[0], y[1]);
    ++out.statistics.segments;
    if (after != before) {
      ode.set_region(after);
      const bool entering = after != Region::kFreeFlight;
      const Region side = entering ? after : before;
      observer->OnContactEvent({t, side == Region::kDrivingContact ? ContactSide::kDriving : ContactSide::kDriven,
                                entering ? ContactTransition::kEnter : ContactTransition::kLeave, y[1]});
    }
    if (!cvode.Restart(t, t_end, y)) return fail(RunOutcome::kSolverFailure, "CVODE: " + cvode.failure());
  }
  if (observer->NextSampleTime() <= t_end) sample(observer->NextSampleTime(), y);
  std::int64_t rhs = 0;
  cvode.Counters(&steps, &rhs);
  ++out.statistics.segments;
  out.statistics.steps = steps;
  out.statistics.rhs_evaluations = rhs;
  out.t_reached_s = t_end;
  out.final_state = {y[0], y[1]};
  return out;
}

}  // namespace gearrattle::core::internal

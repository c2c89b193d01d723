#include "propagator.h"

#include <cmath>
#include <numbers>

#include "gearrattle/input_error.h"

namespace gearrattle::core::internal {

Region InitialRegion(const Model& model, const State& state, double theta) {
  const double b = model.half_backlash_m;
  const double force = model.mean_force_n + model.force_amplitude_n * std::sin(theta);
  if (state.x_m > b) return Region::kDrivingContact;
  if (state.x_m < -b) return Region::kDrivenContact;
  if (state.x_m == b) {
    if (state.v_m_s != 0.0) return state.v_m_s > 0.0 ? Region::kDrivingContact : Region::kFreeFlight;
    return force >= 0.0 ? Region::kDrivingContact : Region::kFreeFlight;
  }
  if (state.x_m == -b) {
    if (state.v_m_s != 0.0) return state.v_m_s < 0.0 ? Region::kDrivenContact : Region::kFreeFlight;
    return force <= 0.0 ? Region::kDrivenContact : Region::kFreeFlight;
  }
  return Region::kFreeFlight;
}

Sample MakeSample(const Model& model, double t, Region region, double x, double v, double a) {
  Sample sample;
  sample.t_s = t;
  sample.x_m = x;
  sample.v_m_s = v;
  sample.a_m_s2 = a;
  sample.region = region;
  sample.damping_force_n = model.DampingIn(region) * v;
  const int side = SideSign(region);
  // With a varying stiffness, the level at the time in the period (a sample exactly on a
  // switch may take either level: the spring force there is what it reports); the
  // constant model skips the reduction to the period, samples being the hot path.
  const double stiffness = !model.mesh ? model.stiffness_n_per_m
                                       : model.StiffnessIn(region, std::fmod(t, model.Period()));
  sample.stiffness_force_n = side == 0 ? 0.0 : stiffness * (x - side * model.half_backlash_m);
  return sample;
}

Sample SampleFromState(const Model& model, double t, double tau, const PhaseState& ps) {
  const State& s = ps.state;
  const int side = SideSign(ps.region);
  const double spring =
      side == 0 ? 0.0 : model.StiffnessIn(ps.region, tau) * (s.x_m - side * model.half_backlash_m);
  const double a =
      (model.Force(tau) - model.DampingIn(ps.region) * s.v_m_s - spring) / model.mass_kg;
  return MakeSample(model, t, ps.region, s.x_m, s.v_m_s, a);
}

std::unique_ptr<Propagator> MakePropagator(const Model& model, const SolverOptions& options) {
  // The forcing phase w tau + phi_0 is formed in every evaluation: keep phi_0 small so that
  // it carries no rounding (models from ResolveModel already are; direct ones may not be).
  Model normalized = model;
  normalized.phase_rad = std::remainder(model.phase_rad, 2.0 * std::numbers::pi);
  switch (options.kind) {
    case SolverKind::kExact: return MakeExactPropagator(normalized);
    case SolverKind::kCvode: return MakeCvodePropagator(normalized, options.cvode);
  }
  throw InvalidInputError({{"model.solver.kind", "?", "exact or cvode", {}}});
}

}  // namespace gearrattle::core::internal

namespace gearrattle::core::internal {

double QuadraturePiece(const Model& model) {
  const double fastest =
      std::max(model.BaseFrequency() * model.HighestOrder(), model.NaturalFrequency());
  return 1.0 / (kQuadraturePiecesPerRadian * fastest);
}

double FreeFlightQuadraturePiece(const Model& model) {
  const double fastest = std::max(model.BaseFrequency() * model.HighestOrder(),
                                  model.DampingIn(Region::kFreeFlight) / model.mass_kg);
  return 1.0 / (kQuadraturePiecesPerRadian * fastest);
}

}  // namespace gearrattle::core::internal

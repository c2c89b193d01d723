#include "branch_events.h"

#include <algorithm>
#include <cmath>

#include "orbit_pass.h"
#include "shooting.h"

namespace gearrattle::core::internal {
namespace {

// Regula falsi (Illinois) iterations for a smooth event, and the bracket width, relative
// to the step, at which it stops: 1e-6 of a step that is itself at most 5 % of the range.
constexpr int kMaxLocateIterations = 40;
constexpr double kLocateTolerance = 1e-6;
// Bisections for a change of arc sequence: 2^-32 of the step, which puts the located
// orbit within ~1e-12 b of grazing (the margin is linear in the parameter), well inside
// kGrazingTolerance.
constexpr int kGrazingBisections = 32;
// The period-2k branch is looked for this far (in the scaled parameter) beyond the
// doubling, from the k orbit displaced this far (in b) along the multiplier's
// eigenvector: close enough to be in the new orbit's basin of Newton, far enough from the
// bifurcation for M^2 - I not to be singular.
constexpr double kDoubledParameterOffset = 1e-3;
constexpr double kDoubledStateOffset = 1e-2;

double Scale(const ScaledMatrix2& m) { return std::exp(m.log_scale); }

}  // namespace

double FoldTest(const Vector3& tangent) { return tangent(2); }

double PeriodDoublingTest(const ScaledMatrix2& monodromy) {
  const double scale = Scale(monodromy);
  return 1.0 + monodromy.m.Trace() * scale + monodromy.m.Determinant() * scale * scale;
}

std::optional<double> NeimarkSackerTest(const ScaledMatrix2& monodromy) {
  const double half_trace = 0.5 * monodromy.m.Trace();
  const double det = monodromy.m.Determinant();
  if (half_trace * half_trace - det >= 0.0) return std::nullopt;  // real multipliers
  return std::exp(monodromy.LogDeterminant()) - 1.0;
}

RunOutcome EventLocator::DescribeOrbit(const Vector3& y, SteadyStateResult* orbit,
                                       Signature* signature) {
  const double lambda = system_->ParameterOf(y);
  const std::optional<Model> model = system_->ModelAt(lambda);
  if (!model) return RunOutcome::kSolverFailure;
  const State z = system_->StateOf(y);
  std::unique_ptr<Propagator> propagator = MakePropagator(*model, spec_.steady.solver);
  PhaseState phase_state{z, InitialRegion(*model, z, model->phase_rad)};
  *orbit = SteadyStateResult{};
  std::vector<State> cycle;
  const RunOutcome outcome =
      WalkOrbit(*model, propagator.get(), system_->multiplicity(), spec_.steady.samples_per_period,
                /*keep_samples=*/false, /*with_floquet=*/true, &phase_state, orbit, cancel_, &cycle);
  if (outcome != RunOutcome::kCompleted) return outcome;
  cycle.back() = z;  // the branch's state: the cycle closes on it to the corrector's tolerance
  orbit->outcome = SteadyOutcome::kConverged;
  orbit->multiplicity = system_->multiplicity();
  orbit->poincare_points = std::move(cycle);
  orbit->statistics = propagator->statistics();
  *signature = {orbit->metrics.status, orbit->metrics.entries_driving,
                orbit->metrics.entries_driven};
  return RunOutcome::kCompleted;
}

std::optional<EventLocator::Trial> EventLocator::TrialAt(const Vector3& y0, const Vector3& t0,
                                                         double s, RunOutcome* outcome) {
  const auto corrected = system_->Correct(y0 + s * t0, t0, cancel_, outcome);
  if (!corrected) return std::nullopt;
  return Trial{corrected->y, BranchSystem::Tangent(corrected->linearization.jacobian, t0),
               corrected->linearization};
}

std::optional<LocatedEvent> EventLocator::LocateSmooth(BranchEvent event, const Vector3& y0,
                                                       const Vector3& t0, double g0, double g1,
                                                       double step, RunOutcome* outcome) {
  auto test = [&](const Trial& trial) -> std::optional<double> {
    switch (event) {
      case BranchEvent::kFold: return FoldTest(trial.tangent);
      case BranchEvent::kPeriodDoubling: return PeriodDoublingTest(trial.linearization.monodromy);
      case BranchEvent::kNeimarkSacker: return NeimarkSackerTest(trial.linearization.monodromy);
      default: return std::nullopt;
    }
  };
  double lo = 0.0, hi = step, glo = g0, ghi = g1;
  std::optional<Trial> best;
  double best_s = step;
  int retained = 0;  // Illinois: halve the value kept twice in a row
  for (int iteration = 0; iteration < kMaxLocateIterations && hi - lo > kLocateTolerance * step;
       ++iteration) {
    double s = hi - ghi * (hi - lo) / (ghi - glo);
    if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
    std::optional<Trial> trial = TrialAt(y0, t0, s, outcome);
    if (!trial) {
      if (*outcome == RunOutcome::kCancelled) return std::nullopt;
      s = 0.5 * (lo + hi);  // the corrector failed here: bisect instead
      trial = TrialAt(y0, t0, s, outcome);
      if (!trial) break;
    }
    const std::optional<double> g = test(*trial);
    if (!g) break;  // the multipliers became real inside: keep what was found
    best = trial;
    best_s = s;
    if ((*g < 0.0) == (glo < 0.0)) {
      lo = s;
      glo = *g;
      if (retained == -1) ghi *= 0.5;
      retained = -1;
    } else {
      hi = s;
      ghi = *g;
      if (retained == 1) glo *= 0.5;
      retained = 1;
    }
  }
  if (!best) return std::nullopt;
  LocatedEvent located;
  located.s = best_s;
  located.y = best->y;
  located.event = event;
  Signature unused;
  *outcome = DescribeOrbit(best->y, &located.orbit, &unused);
  if (*outcome != RunOutcome::kCompleted) return std::nullopt;
  if (event == BranchEvent::kPeriodDoubling) {
    located.doubled = FindDoubledBranch(best->y, best->linearization.monodromy);
  }
  return located;
}

std::optional<LocatedEvent> EventLocator::LocateGrazing(const Vector3& y0, const Vector3& t0,
                                                        const Signature& sig0, double step,
                                                        RunOutcome* outcome) {
  double lo = 0.0, hi = step;
  LocatedEvent located;
  located.event = BranchEvent::kGrazing;
  located.y = y0;
  bool have = false;
  for (int i = 0; i < kGrazingBisections; ++i) {
    const double s = 0.5 * (lo + hi);
    const std::optional<Trial> trial = TrialAt(y0, t0, s, outcome);
    if (!trial) {
      if (*outcome == RunOutcome::kCancelled) return std::nullopt;
      break;
    }
    SteadyStateResult orbit;
    Signature signature;
    *outcome = DescribeOrbit(trial->y, &orbit, &signature);
    if (*outcome != RunOutcome::kCompleted) return std::nullopt;
    if (signature == sig0) {
      // Still the old sequence of arcs: the closest such point is the grazing one.
      lo = s;
      located.s = s;
      located.y = trial->y;
      located.orbit = std::move(orbit);
      have = true;
    } else {
      hi = s;
    }
  }
  if (!have) {
    Signature unused;
    *outcome = DescribeOrbit(y0, &located.orbit, &unused);
    if (*outcome != RunOutcome::kCompleted) return std::nullopt;
  }
  return located;
}

std::optional<DoubledStart> EventLocator::FindDoubledBranch(const Vector3& y,
                                                            const ScaledMatrix2& monodromy) {
  // An eigenvector of M for mu = -1: a row of M + I is orthogonal to it.
  const double scale = Scale(monodromy);
  const Matrix2& m = monodromy.m;
  const double r11 = m.a11 * scale + 1.0, r12 = m.a12 * scale;
  const double r21 = m.a21 * scale, r22 = m.a22 * scale + 1.0;
  State direction = std::hypot(r11, r12) >= std::hypot(r21, r22) ? State{-r12, r11}
                                                                 : State{r22, -r21};
  const State z = system_->StateOf(y);
  // Unit length in the scaled space (x / b, v / (b w_n)), then kDoubledStateOffset of it.
  const double size = std::hypot(direction.x_m / system_->length_scale(),
                                 direction.v_m_s / system_->velocity_scale());
  if (!(size > 0.0)) return std::nullopt;
  direction = {direction.x_m / size, direction.v_m_s / size};
  for (const double side : {1.0, -1.0}) {
    const Vector3 at = y + Vector3(0.0, 0.0, side * kDoubledParameterOffset);
    const double lambda = system_->ParameterOf(at);
    const std::optional<Model> model = system_->ModelAt(lambda);
    if (!model) continue;
    StroboscopicMap map(*model, spec_.steady.solver);
    for (const double sign : {1.0, -1.0}) {
      const State guess{z.x_m + sign * kDoubledStateOffset * direction.x_m,
                        z.v_m_s + sign * kDoubledStateOffset * direction.v_m_s};
      const ShootingResult shot =
          Shoot(&map, guess, 2 * system_->multiplicity(), 40, 1e-12, cancel_);
      if (!shot.converged || shot.multiplicity != 2 * system_->multiplicity()) continue;
      return DoubledStart{shot.state, lambda};
    }
  }
  return std::nullopt;
}

std::vector<LocatedEvent> EventLocator::Locate(const Vector3& y0, const Vector3& t0,
                                               const Linearization& l0, const Signature& sig0,
                                               const Vector3& y1, const Vector3& t1,
                                               const Linearization& l1, const Signature& sig1,
                                               double step, RunOutcome* outcome) {
  static_cast<void>(y1);
  std::vector<LocatedEvent> events;
  auto add = [&](std::optional<LocatedEvent> event) {
    if (event) events.push_back(std::move(*event));
  };
  *outcome = RunOutcome::kCompleted;
  const double f0 = FoldTest(t0), f1 = FoldTest(t1);
  if ((f0 < 0.0) != (f1 < 0.0)) add(LocateSmooth(BranchEvent::kFold, y0, t0, f0, f1, step, outcome));
  const double p0 = PeriodDoublingTest(l0.monodromy), p1 = PeriodDoublingTest(l1.monodromy);
  if (*outcome == RunOutcome::kCompleted && (p0 < 0.0) != (p1 < 0.0)) {
    add(LocateSmooth(BranchEvent::kPeriodDoubling, y0, t0, p0, p1, step, outcome));
  }
  const std::optional<double> n0 = NeimarkSackerTest(l0.monodromy);
  const std::optional<double> n1 = NeimarkSackerTest(l1.monodromy);
  if (*outcome == RunOutcome::kCompleted && n0 && n1 && ((*n0 < 0.0) != (*n1 < 0.0))) {
    add(LocateSmooth(BranchEvent::kNeimarkSacker, y0, t0, *n0, *n1, step, outcome));
  }
  if (*outcome == RunOutcome::kCompleted && !(sig0 == sig1)) {
    add(LocateGrazing(y0, t0, sig0, step, outcome));
  }
  std::sort(events.begin(), events.end(),
            [](const LocatedEvent& a, const LocatedEvent& b) { return a.s < b.s; });
  return events;
}

}  // namespace gearrattle::core::internal

// Internal: what happens between two accepted points of a branch, for every engine. Test
// functions are evaluated at both; where one changes sign the event is located by regula
// falsi along the predictor from the earlier point (each trial a corrected point of the
// branch):
//   fold             the tangent's parameter component (a multiplier through +1)
//   period doubling  det(M + I) = prod (1 + mu_i) (a real multiplier through -1)
//   Neimark-Sacker   prod_{i<j} (mu_i mu_j - 1) while there is a complex pair (for the
//                    gear pair's two multipliers, det M - 1), confirmed at the located
//                    point by the engine (a neutral saddle, mu_i mu_j = 1 with both real,
//                    changes the product's sign too)
// A change of the orbit's sequence of arcs (its entry counts) is not a sign change of a
// smooth function: it is located by bisection, and reported as grazing. The engine's
// problem (branch_tracer.h) evaluates the tests; the search is written here once.
#pragma once

#include <algorithm>
#include <optional>
#include <utility>
#include <vector>

#include "branch_corrector.h"
#include "gearrattle/continuation.h"

namespace gearrattle::core::internal {

template <class Problem>
struct LocatedEvent {
  double s = 0.0;  // arclength from the earlier point
  typename Problem::Vector y;
  BranchEvent event = BranchEvent::kNone;
  typename Problem::Orbit orbit;
  std::optional<typename Problem::DoubledStart> doubled;
};

// An accepted point's tangent and linearization, as the events see it.
template <class Problem>
struct BranchEnds {
  const typename Problem::Vector& y;
  const typename Problem::Vector& tangent;
  const typename Problem::Linearization& linearization;
  const typename Problem::Signature& signature;
};

template <class Problem>
class EventLocator {
 public:
  using Vector = typename Problem::Vector;
  using Event = LocatedEvent<Problem>;

  EventLocator(Problem* problem, const CancellationToken* cancel)
      : problem_(problem), cancel_(cancel) {}

  // The events between `from` and `to`, reached from `from` by a step of `step`, sorted
  // along the branch. Events that cannot be located (a corrector failure inside the
  // step) are reported at the better end of their bracket.
  std::vector<Event> Locate(const BranchEnds<Problem>& from, const BranchEnds<Problem>& to,
                            double step, RunOutcome* outcome) {
    std::vector<Event> events;
    auto add = [&](std::optional<Event> event) {
      if (event) events.push_back(std::move(*event));
    };
    *outcome = RunOutcome::kCompleted;
    const double f0 = problem_->FoldTest(from.tangent), f1 = problem_->FoldTest(to.tangent);
    if ((f0 < 0.0) != (f1 < 0.0)) {
      add(LocateSmooth(BranchEvent::kFold, from.y, from.tangent, f0, f1, step, outcome));
    }
    const double p0 = problem_->PeriodDoublingTest(from.linearization.monodromy);
    const double p1 = problem_->PeriodDoublingTest(to.linearization.monodromy);
    if (*outcome == RunOutcome::kCompleted && (p0 < 0.0) != (p1 < 0.0)) {
      add(LocateSmooth(BranchEvent::kPeriodDoubling, from.y, from.tangent, p0, p1, step, outcome));
    }
    const std::optional<double> n0 = problem_->NeimarkSackerTest(from.linearization.monodromy);
    const std::optional<double> n1 = problem_->NeimarkSackerTest(to.linearization.monodromy);
    if (*outcome == RunOutcome::kCompleted && n0 && n1 && ((*n0 < 0.0) != (*n1 < 0.0))) {
      add(LocateSmooth(BranchEvent::kNeimarkSacker, from.y, from.tangent, *n0, *n1, step, outcome));
    }
    if (*outcome == RunOutcome::kCompleted && !(from.signature == to.signature)) {
      add(LocateGrazing(from.y, from.tangent, from.signature, step, outcome));
    }
    std::sort(events.begin(), events.end(),
              [](const Event& a, const Event& b) { return a.s < b.s; });
    return events;
  }

 private:
  // Regula falsi (Illinois) iterations for a smooth event, and the bracket width, relative
  // to the step, at which it stops: 1e-6 of a step that is itself at most 5 % of the range.
  static constexpr int kMaxLocateIterations = 40;
  static constexpr double kLocateTolerance = 1e-6;
  // Bisections for a change of arc sequence: 2^-32 of the step, which puts the located
  // orbit within ~1e-12 of the length scale of grazing (the margin is linear in the
  // parameter), well inside the grazing tolerance.
  static constexpr int kGrazingBisections = 32;
  // Branch switching at a doubling: the distance along the doubled branch's tangent (in
  // the scaled space, 1e-2 of the length scale: its two strobe points then lie ~2e-2
  // apart, far above MergesIntoHalfPeriod's 1e-3), how far the corrected point may lie
  // from the doubling (the branch is a parabola in the parameter: h^2 is small beside h),
  // and the longest period looked for (the services' bound on a period's multiplicity).
  static constexpr double kSwitchDistance = 1e-2;
  static constexpr double kSwitchReach = 3e-2;
  static constexpr int kMaxDoubledMultiplicity = 64;

  struct Trial {
    Vector y;
    Vector tangent;
    typename Problem::Linearization linearization;
  };

  std::optional<Trial> TrialAt(const Vector& y0, const Vector& t0, double s, RunOutcome* outcome) {
    const Vector prediction = y0 + s * t0;
    auto corrected = CorrectOnBranch(problem_, prediction, t0, problem_->corrector(), cancel_, outcome);
    if (!corrected) return std::nullopt;
    return Trial{corrected->y, problem_->Tangent(corrected->linearization.jacobian, t0),
                 std::move(corrected->linearization)};
  }

  std::optional<double> Test(BranchEvent event, const Trial& trial) const {
    switch (event) {
      case BranchEvent::kFold: return problem_->FoldTest(trial.tangent);
      case BranchEvent::kPeriodDoubling:
        return problem_->PeriodDoublingTest(trial.linearization.monodromy);
      case BranchEvent::kNeimarkSacker:
        return problem_->NeimarkSackerTest(trial.linearization.monodromy);
      default: return std::nullopt;
    }
  }

  std::optional<Event> LocateSmooth(BranchEvent event, const Vector& y0, const Vector& t0,
                                    double g0, double g1, double step, RunOutcome* outcome) {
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
      const std::optional<double> g = Test(event, *trial);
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
    // A test that changed sign for another reason than its event (a product of
    // multipliers through 1 that are not a complex pair on the unit circle) is no event.
    if (!problem_->Confirms(event, best->linearization.monodromy)) return std::nullopt;
    Event located;
    located.s = best_s;
    located.y = best->y;
    located.event = event;
    typename Problem::Signature unused;
    *outcome = problem_->DescribeOrbit(best->y, &located.orbit, &unused, cancel_);
    if (*outcome != RunOutcome::kCompleted) return std::nullopt;
    if (event == BranchEvent::kPeriodDoubling) {
      located.doubled = SwitchToDoubledBranch(best->y, best->linearization.monodromy, outcome);
      if (*outcome == RunOutcome::kCancelled) return std::nullopt;
      *outcome = RunOutcome::kCompleted;
    }
    return located;
  }

  // The start of the period-2k branch at the doubling at y (branch switching): the null
  // vector e of M + I (scaled) is the doubled branch's tangent there, so Newton for the
  // period-2k problem from y + h e, on the hyperplane through it normal to e, starts
  // O(h^2) from that branch, on whichever side of the doubling it lies. The period-k
  // branch, a fixed-point set of P^2k as well, crosses the hyperplane too; a landing there
  // is told by its least period and passed over. Tried with h and -h (the branch's two
  // halves are one orbit, shifted by k periods).
  std::optional<typename Problem::DoubledStart> SwitchToDoubledBranch(
      const Vector& y, const typename Problem::Linearization::Monodromy& monodromy,
      RunOutcome* outcome) {
    const int k = problem_->multiplicity();
    if (2 * k > kMaxDoubledMultiplicity) return std::nullopt;
    const std::optional<Vector> direction = problem_->DoublingDirection(monodromy);
    if (!direction) return std::nullopt;
    Problem doubled = *problem_;
    doubled.SetMultiplicity(2 * k);
    for (const double h : {kSwitchDistance, -kSwitchDistance}) {
      const Vector prediction = y + h * *direction;
      const auto corrected =
          CorrectOnBranch(&doubled, prediction, *direction, doubled.corrector(), cancel_, outcome);
      if (*outcome == RunOutcome::kCancelled) return std::nullopt;
      if (!corrected || (corrected->y - y).norm() > kSwitchReach) continue;
      typename Problem::Orbit orbit;
      typename Problem::Signature signature;
      *outcome = doubled.DescribeOrbit(corrected->y, &orbit, &signature, cancel_);
      if (*outcome == RunOutcome::kCancelled) return std::nullopt;
      if (*outcome != RunOutcome::kCompleted || doubled.MergesIntoHalfPeriod(orbit)) continue;
      return doubled.DoubledStartAt(corrected->y);
    }
    return std::nullopt;
  }

  std::optional<Event> LocateGrazing(const Vector& y0, const Vector& t0,
                                     const typename Problem::Signature& sig0, double step,
                                     RunOutcome* outcome) {
    double lo = 0.0, hi = step;
    Event located;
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
      typename Problem::Orbit orbit;
      typename Problem::Signature signature;
      *outcome = problem_->DescribeOrbit(trial->y, &orbit, &signature, cancel_);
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
      typename Problem::Signature unused;
      *outcome = problem_->DescribeOrbit(y0, &located.orbit, &unused, cancel_);
      if (*outcome != RunOutcome::kCompleted) return std::nullopt;
    }
    return located;
  }

  Problem* problem_;
  const CancellationToken* cancel_;
};

}  // namespace gearrattle::core::internal

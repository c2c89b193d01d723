// Internal: what happens between two accepted points of a branch. Test functions are
// evaluated at both; where one changes sign the event is located by regula falsi along
// the predictor from the earlier point (each trial a corrected point of the branch):
//   fold             the tangent's parameter component (a multiplier through +1)
//   period doubling  det(M + I) = (1 + mu1)(1 + mu2) (a real multiplier through -1)
//   Neimark-Sacker   det M - 1 while the multipliers are a complex pair
// A change of the orbit's sequence of arcs (its impact status or entry counts) is not a
// sign change of a smooth function: it is located by bisection, and reported as grazing.
#pragma once

#include <optional>
#include <vector>

#include "branch_system.h"
#include "gearrattle/continuation.h"

namespace gearrattle::core::internal {

// What the arc sequence of an orbit looks like, coarsely: a change means a contact was
// gained or lost between two branch points.
struct Signature {
  ImpactStatus status = ImpactStatus::kNoContact;
  int entries_driving = -1;
  int entries_driven = -1;
  bool operator==(const Signature&) const = default;
};

struct DoubledStart {
  State state;
  double value = 0.0;
};

struct LocatedEvent {
  double s = 0.0;  // arclength from the earlier point
  Vector3 y;
  BranchEvent event = BranchEvent::kNone;
  SteadyStateResult orbit;
  std::optional<DoubledStart> doubled;
};

class EventLocator {
 public:
  EventLocator(BranchSystem* system, const ContinuationSpec& spec, const CancellationToken* cancel)
      : system_(system), spec_(spec), cancel_(cancel) {}

  // The orbit at y (k periods from its strobe point): metrics, Floquet analysis, the k
  // strobe points; and its signature.
  RunOutcome DescribeOrbit(const Vector3& y, SteadyStateResult* orbit, Signature* signature);

  // The events between (y0, t0) and (y1, t1), reached from y0 by a step of `step`, sorted
  // along the branch. Events that cannot be located (a corrector failure inside the
  // step) are reported at the better end of their bracket.
  std::vector<LocatedEvent> Locate(const Vector3& y0, const Vector3& t0, const Linearization& l0,
                                   const Signature& sig0, const Vector3& y1, const Vector3& t1,
                                   const Linearization& l1, const Signature& sig1, double step,
                                   RunOutcome* outcome);

 private:
  struct Trial {
    Vector3 y;
    Vector3 tangent;
    Linearization linearization;
  };
  std::optional<Trial> TrialAt(const Vector3& y0, const Vector3& t0, double s, RunOutcome* outcome);
  std::optional<LocatedEvent> LocateSmooth(BranchEvent event, const Vector3& y0, const Vector3& t0,
                                           double g0, double g1, double step, RunOutcome* outcome);
  std::optional<LocatedEvent> LocateGrazing(const Vector3& y0, const Vector3& t0,
                                            const Signature& sig0, double step,
                                            RunOutcome* outcome);
  std::optional<DoubledStart> FindDoubledBranch(const Vector3& y, const ScaledMatrix2& monodromy);

  BranchSystem* system_;
  const ContinuationSpec& spec_;
  const CancellationToken* cancel_;
};

// The test functions at a point (tangent t, linearization l).
double FoldTest(const Vector3& tangent);
double PeriodDoublingTest(const ScaledMatrix2& monodromy);
// det M - 1, or nullopt when the multipliers are real.
std::optional<double> NeimarkSackerTest(const ScaledMatrix2& monodromy);

}  // namespace gearrattle::core::internal

#include "gearrattle/continuation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "branch_events.h"
#include "branch_system.h"
#include "gearrattle/model.h"
#include "orbit_pass.h"

namespace gearrattle::core {
namespace {

using internal::BranchSystem;
using internal::Vector3;

// Step control: a step whose corrector took at most this many iterations grows, one that
// took at least kSlowIterations shrinks (a good predictor converges in 2-4).
constexpr int kFastIterations = 2;
constexpr int kSlowIterations = 5;
constexpr double kGrowth = 1.5;
// A period-2j orbit whose strobe points j periods apart are closer than this (scaled by
// b and b w_n) is the period-j orbit at its period doubling: away from the bifurcation
// the points of a 2-cycle lie far apart (1e-2 and more at the defaults), at the located
// point they differ by ~1e-5.
constexpr double kMergeSeparation = 1e-3;

bool IsContinuous(SweepParameter p) {
  return !IsIntegerParameter(p) && GroupOf(p) != ParameterGroup::kInitialState;
}

}  // namespace

std::string_view ToString(BranchEvent event) {
  switch (event) {
    case BranchEvent::kNone: return "none";
    case BranchEvent::kFold: return "fold";
    case BranchEvent::kPeriodDoubling: return "period_doubling";
    case BranchEvent::kNeimarkSacker: return "neimark_sacker";
    case BranchEvent::kGrazing: return "grazing";
  }
  return "unknown";
}

std::string_view ToString(BranchEnd end) {
  switch (end) {
    case BranchEnd::kLeftInterval: return "left_interval";
    case BranchEnd::kMaxPoints: return "max_points";
    case BranchEnd::kStepTooSmall: return "step_too_small";
    case BranchEnd::kNoStartingOrbit: return "no_starting_orbit";
    case BranchEnd::kCancelled: return "cancelled";
    case BranchEnd::kSolverFailure: return "solver_failure";
  }
  return "unknown";
}

void ContinuationSpec::CheckInto(ViolationCollector* v) const {
  if (!IsContinuous(parameter)) {
    v->Add("continuation.parameter", std::string(ToString(parameter)),
           "a continuous model input (not a number of teeth, not the initial state)");
  }
  if (const std::optional<std::string> conflict = FormConflict(parameter, loading)) {
    v->Add("continuation.parameter", std::string(ToString(parameter)), *conflict);
  }
  v->RequireFinite("continuation.start", start);
  if (v->RequireFinite("continuation.stop", stop) && std::isfinite(start) && !(stop != start)) {
    v->Add("continuation.stop", FormatDouble(stop), "different from start");
  }
  v->RequireIntInRange("continuation.max_points", max_points, 1, 1000000);
  v->RequireInRange("continuation.initial_step", initial_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.max_step", max_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.min_step", min_step, 1e-15, 1e-2, true);
  steady.CheckInto(v);
}

namespace {

// The branch being traced: the last accepted point, its tangent and its linearization.
struct Node {
  Vector3 y;
  Vector3 tangent;
  internal::Linearization linearization;
};

class Tracer {
 public:
  Tracer(const ContinuationSpec& spec, const CancellationToken* cancel,
         const BranchCallback& on_point)
      : spec_(spec), cancel_(cancel), on_point_(on_point) {}

  ContinuationSummary Run();

 private:
  bool Start(Node* node);
  // One predictor-corrector step from `node` (shrinking the step as needed); false when
  // the branch ends (summary_ says why).
  bool Step(Node* node);
  // Whether a period-k orbit (k even) is a period-k/2 one to within kMergeSeparation.
  bool MergesIntoHalfPeriod(const SteadyStateResult& orbit) const;
  // Restarts the branch at y with half the period, towards stop.
  bool SwitchToHalfPeriod(const Vector3& y, Node* node);
  // The last point, exactly at the interval's end the branch crossed.
  void FinishAtBoundary(const Node& inside, double boundary);
  void Emit(const Vector3& y, SteadyStateResult orbit, BranchEvent event, int iterations,
            const internal::DoubledStart* doubled = nullptr);
  bool Inside(double lambda) const {
    return lambda >= std::min(spec_.start, spec_.stop) && lambda <= std::max(spec_.start, spec_.stop);
  }
  void End(BranchEnd end, std::string message) {
    summary_.end = end;
    summary_.message = std::move(message);
  }
  void EndOnOutcome(RunOutcome outcome) {
    if (outcome == RunOutcome::kCancelled) {
      End(BranchEnd::kCancelled, "cancelled by the caller");
    } else {
      End(BranchEnd::kSolverFailure, system_->failure());
    }
  }

  const ContinuationSpec& spec_;
  const CancellationToken* cancel_;
  const BranchCallback& on_point_;
  std::optional<Model> start_model_;
  std::optional<BranchSystem> system_;
  std::optional<internal::EventLocator> events_;
  ContinuationSummary summary_;
  double step_ = 0.0;
  bool just_switched_ = false;  // the node is a period doubling the branch switched at
  internal::Signature last_signature_;
};

ContinuationSummary Tracer::Run() {
  Node node;
  if (!Start(&node)) return summary_;
  step_ = spec_.initial_step;
  while (summary_.points < static_cast<std::size_t>(spec_.max_points)) {
    if (IsCancelled(cancel_)) {
      End(BranchEnd::kCancelled, "cancelled by the caller");
      return summary_;
    }
    if (!Step(&node)) return summary_;
  }
  End(BranchEnd::kMaxPoints, "max_points reached");
  return summary_;
}

bool Tracer::Start(Node* node) {
  ModelInputSpecs specs{spec_.gear_pair, spec_.loading, spec_.steady.initial_state};
  ApplySweepValue(spec_.parameter, spec_.start, &specs);
  const Model start_model = ResolveModel(specs.gear_pair, specs.loading, spec_.damping_law).model;
  SteadyStateOptions options = spec_.steady;
  options.keep_orbit_samples = false;
  const SteadyStateResult steady = SolveSteadyState(start_model, options, cancel_);
  if (!steady.converged()) {
    End(steady.outcome == SteadyOutcome::kCancelled ? BranchEnd::kCancelled
                                                    : BranchEnd::kNoStartingOrbit,
        "no periodic orbit at the start (" + std::string(ToString(steady.outcome)) +
            "): the motion there may not be periodic; see the Lyapunov exponents");
    return false;
  }
  summary_.multiplicity = steady.multiplicity;
  start_model_ = start_model;
  system_.emplace(spec_, steady.multiplicity, start_model);
  events_.emplace(&*system_, spec_, cancel_);
  // Refined at the fixed parameter value: the constraint of the tangent (0, 0, 1).
  RunOutcome outcome = RunOutcome::kCompleted;
  const auto refined =
      system_->Correct(system_->Scale(steady.poincare_points.back(), spec_.start),
                       Vector3(0.0, 0.0, 1.0), cancel_, &outcome);
  if (!refined) {
    if (outcome != RunOutcome::kCompleted) {
      EndOnOutcome(outcome);
    } else {
      End(BranchEnd::kNoStartingOrbit, "the starting orbit could not be refined by Newton");
    }
    return false;
  }
  node->y = refined->y;
  node->linearization = refined->linearization;
  const double direction = spec_.stop > spec_.start ? 1.0 : -1.0;
  node->tangent = BranchSystem::Tangent(refined->linearization.jacobian,
                                        Vector3(0.0, 0.0, direction));
  SteadyStateResult orbit;
  outcome = events_->DescribeOrbit(node->y, &orbit, &last_signature_);
  if (outcome != RunOutcome::kCompleted) {
    EndOnOutcome(outcome);
    return false;
  }
  Emit(node->y, std::move(orbit), BranchEvent::kNone, refined->iterations);
  return true;
}

bool Tracer::Step(Node* node) {
  for (;;) {
    const Vector3 prediction = node->y + step_ * node->tangent;
    RunOutcome outcome = RunOutcome::kCompleted;
    const auto corrected = system_->Correct(prediction, node->tangent, cancel_, &outcome);
    if (outcome == RunOutcome::kCancelled) {
      EndOnOutcome(outcome);
      return false;
    }
    // A corrector that failed, or converged to a point farther than the step (it jumped
    // to another piece of the branch), is retried with half the step.
    if (!corrected || (corrected->y - prediction).norm() > step_) {
      step_ *= 0.5;
      if (step_ < spec_.min_step) {
        End(BranchEnd::kStepTooSmall,
            "the corrector fails at the smallest step near " +
                std::string(ToString(spec_.parameter)) + " = " +
                FormatDouble(system_->ParameterOf(node->y)) +
                (outcome == RunOutcome::kSolverFailure ? ": " + system_->failure()
                                                       : std::string(": a non-smooth point?")));
        return false;
      }
      continue;
    }
    const double lambda = system_->ParameterOf(corrected->y);
    if (!Inside(lambda)) {
      FinishAtBoundary(*node, lambda > std::max(spec_.start, spec_.stop)
                                  ? std::max(spec_.start, spec_.stop)
                                  : std::min(spec_.start, spec_.stop));
      return false;
    }
    Node next{corrected->y,
              BranchSystem::Tangent(corrected->linearization.jacobian, node->tangent),
              corrected->linearization};
    SteadyStateResult next_orbit;
    internal::Signature next_signature;
    outcome = events_->DescribeOrbit(next.y, &next_orbit, &next_signature);
    if (outcome != RunOutcome::kCompleted) {
      EndOnOutcome(outcome);
      return false;
    }
    // Events between the two points, in branch order, then the new point.
    std::vector<internal::LocatedEvent> events =
        events_->Locate(node->y, node->tangent, node->linearization, last_signature_, next.y,
                        next.tangent, next.linearization, next_signature, step_, &outcome);
    if (just_switched_) {
      // The step from the doubling it restarted at: that doubling is reported already.
      std::erase_if(events, [](const internal::LocatedEvent& e) {
        return e.event == BranchEvent::kPeriodDoubling;
      });
      just_switched_ = false;
    }
    if (outcome == RunOutcome::kCancelled) {
      EndOnOutcome(outcome);
      return false;
    }
    for (internal::LocatedEvent& event : events) {
      if (summary_.points >= static_cast<std::size_t>(spec_.max_points)) return true;
      if (event.event == BranchEvent::kFold && MergesIntoHalfPeriod(event.orbit)) {
        // Not a fold: the period-k orbit merges into the period-k/2 one at the latter's
        // period doubling (seen from P^k, a pitchfork whose two halves are the same
        // orbit shifted by k/2 periods). The branch goes on along the k/2 orbit.
        Emit(event.y, std::move(event.orbit), BranchEvent::kPeriodDoubling, 0);
        return SwitchToHalfPeriod(event.y, node);
      }
      Emit(event.y, std::move(event.orbit), event.event, 0, event.doubled ? &*event.doubled : nullptr);
    }
    if (summary_.points >= static_cast<std::size_t>(spec_.max_points)) return true;
    Emit(next.y, std::move(next_orbit), BranchEvent::kNone, corrected->iterations);
    last_signature_ = next_signature;
    if (corrected->iterations <= kFastIterations) step_ = std::min(kGrowth * step_, spec_.max_step);
    if (corrected->iterations >= kSlowIterations) step_ /= kGrowth;
    *node = std::move(next);
    return true;
  }
}

bool Tracer::MergesIntoHalfPeriod(const SteadyStateResult& orbit) const {
  const std::vector<State>& cycle = orbit.poincare_points;
  const std::size_t k = cycle.size();
  if (k < 2 || k % 2 != 0) return false;
  const State& half = cycle[k / 2 - 1];
  const State& whole = cycle[k - 1];
  const double separation =
      std::max(std::abs(half.x_m - whole.x_m) / system_->length_scale(),
               std::abs(half.v_m_s - whole.v_m_s) / system_->velocity_scale());
  return separation < kMergeSeparation;
}

bool Tracer::SwitchToHalfPeriod(const Vector3& y, Node* node) {
  const int k = system_->multiplicity() / 2;
  system_.emplace(spec_, k, *start_model_);
  events_.emplace(&*system_, spec_, cancel_);
  RunOutcome outcome = RunOutcome::kCompleted;
  const auto refined = system_->Correct(y, Vector3(0.0, 0.0, 1.0), cancel_, &outcome);
  if (!refined) {
    if (outcome != RunOutcome::kCompleted) {
      EndOnOutcome(outcome);
    } else {
      End(BranchEnd::kStepTooSmall, "the period-" + std::to_string(k) +
                                        " orbit at the period doubling did not converge");
    }
    return false;
  }
  node->y = refined->y;
  node->linearization = refined->linearization;
  node->tangent = BranchSystem::Tangent(refined->linearization.jacobian,
                                        Vector3(0.0, 0.0, spec_.stop > spec_.start ? 1.0 : -1.0));
  SteadyStateResult orbit;
  outcome = events_->DescribeOrbit(node->y, &orbit, &last_signature_);
  if (outcome != RunOutcome::kCompleted) {
    EndOnOutcome(outcome);
    return false;
  }
  step_ = spec_.initial_step;
  just_switched_ = true;
  summary_.multiplicity = k;
  return true;
}

void Tracer::FinishAtBoundary(const Node& inside, double boundary) {
  // The point at lambda = boundary exactly: the corrector with the constraint
  // (0, 0, 1) . (y - y_b) = 0, from the last point's state.
  Vector3 prediction = inside.y;
  prediction(2) = boundary / std::abs(spec_.stop - spec_.start);
  RunOutcome outcome = RunOutcome::kCompleted;
  const auto last = system_->Correct(prediction, Vector3(0.0, 0.0, 1.0), cancel_, &outcome);
  if (!last) {
    if (outcome != RunOutcome::kCompleted) {
      EndOnOutcome(outcome);
    } else {
      End(BranchEnd::kLeftInterval, "left the interval (the point at its end did not converge)");
    }
    return;
  }
  SteadyStateResult orbit;
  internal::Signature signature;
  outcome = events_->DescribeOrbit(last->y, &orbit, &signature);
  if (outcome != RunOutcome::kCompleted) {
    EndOnOutcome(outcome);
    return;
  }
  if (summary_.points < static_cast<std::size_t>(spec_.max_points)) {
    Emit(last->y, std::move(orbit), BranchEvent::kNone, last->iterations);
  }
  End(BranchEnd::kLeftInterval,
      "reached " + std::string(ToString(spec_.parameter)) + " = " + FormatDouble(boundary));
}

void Tracer::Emit(const Vector3& y, SteadyStateResult orbit, BranchEvent event, int iterations,
                  const internal::DoubledStart* doubled) {
  BranchPoint point;
  point.index = summary_.points;
  point.value = system_->ParameterOf(y);
  point.event = event;
  point.orbit = std::move(orbit);
  point.orbit.periods_to_converge = iterations;
  if (doubled != nullptr) {
    point.doubled_branch_start = doubled->state;
    point.doubled_branch_value = doubled->value;
  }
  ++summary_.points;
  if (on_point_) on_point_(point);
}

}  // namespace

ContinuationSummary Continue(const ContinuationSpec& spec, const CancellationToken* cancel,
                             const BranchCallback& on_point) {
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();
  const auto started = std::chrono::steady_clock::now();
  ContinuationSummary summary = Tracer(spec, cancel, on_point).Run();
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core

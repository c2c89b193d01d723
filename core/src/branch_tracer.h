// Internal: pseudo-arclength continuation of a branch of period-k orbits, written once
// for every engine. The branch lives in y = (scaled strobe state, lambda / |stop - start|);
// each step predicts along the tangent, corrects by Newton (branch_corrector.h), locates
// the events between the two points (branch_events.h) and reports them and the new point
// in branch order. A period-2j branch that folds onto a period-j orbit is its period
// doubling: the trace goes on along the period-j branch.
//
// A problem is an engine's map and what it knows of its orbits. It provides:
//   Vector                     y, 2N + 1 entries (Eigen, fixed or dynamic size)
//   Linearization              .residual (2N), .jacobian (2N x 2N+1), .monodromy (of
//                              type Linearization::Monodromy)
//   Orbit, Signature, DoubledStart   the engine's orbit, its arc sequence (==), the
//                              start of a doubled branch
//   Linearize(y, &l, cancel)   F and J at y (a RunOutcome; failure() says why)
//   Tangent(jacobian, previous)  the unit null vector of J, oriented along previous
//   ParameterOf(y)             lambda
//   DescribeOrbit(y, &orbit, &signature, cancel)   the orbit at y, k periods
//   FoldTest(tangent), PeriodDoublingTest(monodromy), NeimarkSackerTest(monodromy)
//   Confirms(event, monodromy)  whether a located test's zero is its event
//   DoublingDirection(monodromy)   the unit null vector of M + I in y's space (its
//                              parameter entry 0): the doubled branch's tangent
//   DoubledStartAt(y)          the doubled branch's start at a point of it
//   MergesIntoHalfPeriod(orbit)  whether a period-k orbit is a period-k/2 one
//   multiplicity(), SetMultiplicity(k), failure(), corrector(); a copy of a problem is
//                              the same problem (the doubled branch is a copy at 2k)
//   Report(index, y, orbit, event, iterations, doubled)   hands a point to the caller
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "branch_corrector.h"
#include "branch_events.h"
#include "gearrattle/continuation.h"
#include "gearrattle/input_error.h"

namespace gearrattle::core::internal {

// Spec: a ContinuationSpec or a system's, for its interval (start, stop), max_points and
// steps (initial_step, max_step, min_step); `parameter` names it in messages.
template <class Problem, class Spec>
class BranchTracer {
 public:
  using Vector = typename Problem::Vector;

  BranchTracer(Problem* problem, const Spec& spec, std::string parameter,
               const CancellationToken* cancel)
      : problem_(problem), spec_(spec), parameter_(std::move(parameter)), cancel_(cancel),
        events_(problem, cancel) {}

  // The branch from `guess` (the steady state at the start, scaled), refined at the fixed
  // parameter value first. The summary's end, message, points and multiplicity.
  ContinuationSummary Run(const Vector& guess) {
    summary_.multiplicity = problem_->multiplicity();
    Node node;
    if (!Start(guess, &node)) return summary_;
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

 private:
  using Linearization = typename Problem::Linearization;
  using Orbit = typename Problem::Orbit;
  using Signature = typename Problem::Signature;

  // Step control: a step whose corrector took at most this many iterations grows, one
  // that took at least kSlowIterations shrinks (a good predictor converges in 2-4).
  static constexpr int kFastIterations = 2;
  static constexpr int kSlowIterations = 5;
  static constexpr double kGrowth = 1.5;

  // The branch being traced: the last accepted point, its tangent and its linearization.
  struct Node {
    Vector y;
    Vector tangent;
    Linearization linearization;
  };

  // (0, ..., 0, sign): the constraint that holds the parameter, or the start's direction.
  Vector ParameterAxis(Eigen::Index rows, double sign) const {
    Vector axis = Vector::Zero(rows);
    axis(rows - 1) = sign;
    return axis;
  }
  double Direction() const { return spec_.stop > spec_.start ? 1.0 : -1.0; }
  bool Inside(double lambda) const {
    return lambda >= std::min(spec_.start, spec_.stop) &&
           lambda <= std::max(spec_.start, spec_.stop);
  }
  std::optional<CorrectedPoint<Problem>> Correct(const Vector& prediction, const Vector& tangent,
                                                 RunOutcome* outcome) {
    return CorrectOnBranch(problem_, prediction, tangent, problem_->corrector(), cancel_, outcome);
  }
  void End(BranchEnd end, std::string message) {
    summary_.end = end;
    summary_.message = std::move(message);
  }
  void EndOnOutcome(RunOutcome outcome) {
    if (outcome == RunOutcome::kCancelled) {
      End(BranchEnd::kCancelled, "cancelled by the caller");
    } else {
      End(BranchEnd::kSolverFailure, problem_->failure());
    }
  }

  // The point refined at the fixed parameter of `y` (the constraint of the tangent
  // (0, ..., 0, 1)), described and reported unless `report` is false; `ending` and the
  // message are the branch's end when it does not correct.
  bool Refine(const Vector& y, Node* node, BranchEnd ending, const std::string& message,
              bool report) {
    RunOutcome outcome = RunOutcome::kCompleted;
    const auto refined = Correct(y, ParameterAxis(y.size(), 1.0), &outcome);
    if (!refined) {
      if (outcome != RunOutcome::kCompleted) {
        EndOnOutcome(outcome);
      } else {
        End(ending, message);
      }
      return false;
    }
    node->y = refined->y;
    node->linearization = refined->linearization;
    node->tangent = problem_->Tangent(refined->linearization.jacobian,
                                      ParameterAxis(y.size(), Direction()));
    Orbit orbit;
    outcome = problem_->DescribeOrbit(node->y, &orbit, &last_signature_, cancel_);
    if (outcome != RunOutcome::kCompleted) {
      EndOnOutcome(outcome);
      return false;
    }
    if (report) Emit(node->y, std::move(orbit), BranchEvent::kNone, refined->iterations);
    return true;
  }

  bool Start(const Vector& guess, Node* node) {
    return Refine(guess, node, BranchEnd::kNoStartingOrbit,
                  "the starting orbit could not be refined by Newton", /*report=*/true);
  }

  // One predictor-corrector step from `node` (shrinking the step as needed); false when
  // the branch ends (summary_ says why).
  bool Step(Node* node) {
    for (;;) {
      const Vector prediction = node->y + step_ * node->tangent;
      RunOutcome outcome = RunOutcome::kCompleted;
      const auto corrected = Correct(prediction, node->tangent, &outcome);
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
              "the corrector fails at the smallest step near " + parameter_ + " = " +
                  FormatDouble(problem_->ParameterOf(node->y)) +
                  (outcome == RunOutcome::kSolverFailure ? ": " + problem_->failure()
                                                         : std::string(": a non-smooth point?")));
          return false;
        }
        continue;
      }
      const double lambda = problem_->ParameterOf(corrected->y);
      if (!Inside(lambda)) {
        FinishAtBoundary(*node, lambda > std::max(spec_.start, spec_.stop)
                                    ? std::max(spec_.start, spec_.stop)
                                    : std::min(spec_.start, spec_.stop));
        return false;
      }
      Node next{corrected->y, problem_->Tangent(corrected->linearization.jacobian, node->tangent),
                corrected->linearization};
      Orbit next_orbit;
      Signature next_signature;
      outcome = problem_->DescribeOrbit(next.y, &next_orbit, &next_signature, cancel_);
      if (outcome != RunOutcome::kCompleted) {
        EndOnOutcome(outcome);
        return false;
      }
      // Events between the two points, in branch order, then the new point.
      std::vector<LocatedEvent<Problem>> events = events_.Locate(
          {node->y, node->tangent, node->linearization, last_signature_},
          {next.y, next.tangent, next.linearization, next_signature}, step_, &outcome);
      if (just_switched_) {
        // The step from the doubling it restarted at: that doubling is reported already.
        std::erase_if(events, [](const LocatedEvent<Problem>& e) {
          return e.event == BranchEvent::kPeriodDoubling;
        });
        just_switched_ = false;
      }
      if (outcome == RunOutcome::kCancelled) {
        EndOnOutcome(outcome);
        return false;
      }
      for (LocatedEvent<Problem>& event : events) {
        if (Full()) return true;
        if (event.event == BranchEvent::kFold && problem_->MergesIntoHalfPeriod(event.orbit)) {
          // Not a fold: the period-k orbit merges into the period-k/2 one at the latter's
          // period doubling (seen from P^k, a pitchfork whose two halves are the same
          // orbit shifted by k/2 periods). The branch goes on along the k/2 orbit.
          Emit(event.y, std::move(event.orbit), BranchEvent::kPeriodDoubling, 0);
          return SwitchToHalfPeriod(event.y, node);
        }
        Emit(event.y, std::move(event.orbit), event.event, 0,
             event.doubled ? &*event.doubled : nullptr);
      }
      if (Full()) return true;
      Emit(next.y, std::move(next_orbit), BranchEvent::kNone, corrected->iterations);
      last_signature_ = next_signature;
      if (corrected->iterations <= kFastIterations) {
        step_ = std::min(kGrowth * step_, spec_.max_step);
      }
      if (corrected->iterations >= kSlowIterations) step_ /= kGrowth;
      *node = std::move(next);
      return true;
    }
  }

  bool Full() const { return summary_.points >= static_cast<std::size_t>(spec_.max_points); }

  // Restarts the branch at y with half the period, towards stop.
  bool SwitchToHalfPeriod(const Vector& y, Node* node) {
    const int k = problem_->multiplicity() / 2;
    problem_->SetMultiplicity(k);
    if (!Refine(y, node, BranchEnd::kStepTooSmall,
                "the period-" + std::to_string(k) + " orbit at the period doubling did not converge",
                /*report=*/false)) {
      return false;
    }
    step_ = spec_.initial_step;
    just_switched_ = true;
    summary_.multiplicity = k;
    return true;
  }

  // The last point, exactly at the interval's end the branch crossed: the corrector with
  // the constraint (0, ..., 0, 1) . (y - y_b) = 0, from the last point's state.
  void FinishAtBoundary(const Node& inside, double boundary) {
    Vector prediction = inside.y;
    prediction(prediction.size() - 1) = boundary / std::abs(spec_.stop - spec_.start);
    Node last;
    if (!Refine(prediction, &last, BranchEnd::kLeftInterval,
                "left the interval (the point at its end did not converge)",
                /*report=*/!Full())) {
      return;
    }
    End(BranchEnd::kLeftInterval, "reached " + parameter_ + " = " + FormatDouble(boundary));
  }

  void Emit(const Vector& y, Orbit orbit, BranchEvent event, int iterations,
            const typename Problem::DoubledStart* doubled = nullptr) {
    problem_->Report(summary_.points, y, std::move(orbit), event, iterations, doubled);
    ++summary_.points;
  }

  Problem* problem_;
  const Spec& spec_;
  const std::string parameter_;
  const CancellationToken* cancel_;
  EventLocator<Problem> events_;
  ContinuationSummary summary_;
  double step_ = 0.0;
  bool just_switched_ = false;  // the node is a period doubling the branch switched at
  Signature last_signature_;
};

}  // namespace gearrattle::core::internal

// The numerical solver: SUNDIALS CVODE (cvode_integrator.h) on the first-order system
// [x' = v, v' = a], with the region (free flight or contact on either side) held by the
// system and switched at the roots of x -+ b (the "cvRocket" pattern: one smooth RHS per
// mode, events between modes, a restart at every event). The physics is in MeshDynamics
// (mesh_dynamics.h); this file is only the event logic.
//
// Behaviour mirrors the exact solver (exact_propagator.cc):
//  - time is kept inside the forcing period: each Advance() restarts CVODE at tau_begin
//    with the current state and stops exactly at tau_end;
//  - arcs are half-open: a sample at the switch time belongs to the new arc, a sample
//    at tau_end to the next Advance();
//  - at a switch x is snapped to +-b (the root is within CVODE's root tolerance of it,
//    about 1e-14 relative in time), the observer gets OnArc, the two one-sided limits
//    kArcEnd / kArcStart (x'' jumps by c v / m under non-linear damping) and the
//    contact event;
//  - near-grazing crossings are not lost (cvode_grazing.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cvode_grazing.h"
#include "cvode_integrator.h"
#include "mesh_dynamics.h"
#include "mesh_schedule.h"
#include "propagator.h"
#include "tangent.h"

namespace gearrattle::core::internal {
namespace {

// Same guard as the exact solver: a switching loop that makes no progress in time is a
// bug or a degenerate input, never a physical motion (contact phases last ~pi / w_d).
constexpr int kMaxArcsWithoutProgress = 64;

// A switch closer than this to tau_end (relative to tau_end) ends the Advance: CVODE
// refuses to start an integration over an interval of a few ulps (CV_TOO_CLOSE), and
// the motion over it is below the resolution of the state anyway.
constexpr double kNegligibleRemainder = 16.0 * std::numeric_limits<double>::epsilon();

// The extremum root functions never return an exact zero. In contact, a and the jerk
// come from a force balance that cancels (k (x - b) and F are both ~600 N while m a is
// ~0.01 N in quasi-static contact), so near a root they are quantized in steps of
// ~ulp(F) / m = 2e-12 m/s^2 while changing by ~10 m/s^3: they are exactly zero on a
// plateau ~1e-13 s wide. CVODE's root finder lands on the plateau, then finds the same
// function zero again a root tolerance (~1e-16 s) later and stops with CV_ILL_INPUT
// ("root found at and very near"). Counting zero as positive turns the plateau into an
// ordinary sign change at one of its edges, which is as good a location of the
// extremum as the plateau allows. The boundary roots keep their exact zeros: those
// mark the snapped start of an arc, which CVODE deactivates until it moves away.
double AwayFromZero(double value) {
  return value != 0.0 ? value : std::numeric_limits<double>::min();
}

// The largest state: (x, v) and, with the tangent, the state-transition matrix Phi of
// the current arc by columns (Phi11, Phi21, Phi12, Phi22).
constexpr int kTangentStateSize = 6;
// The power integrals int F x' and int c x'^2, as CVODE quadratures.
constexpr int kPowerQuadratures = 2;
using StateBuffer = std::array<double, kTangentStateSize>;

// The equation of motion in the current region, as CVODE's system; with `tangent`, also
// its variational equations Phi' = J Phi, J = [[0, 1], [da/dx, da/dv]] (the general route
// to the monodromy, for models without closed-form arcs).
class MeshSystem final : public OdeSystem {
 public:
  MeshSystem(const MeshDynamics* dynamics, bool tangent)
      : dynamics_(dynamics), tangent_(tangent) {}

  void set_region(Region region) { region_ = region; }
  Region region() const { return region_; }
  int size() const { return tangent_ ? kTangentStateSize : 2; }

  void RightHandSide(double tau, const double* y, double* y_dot) const override {
    y_dot[0] = y[1];
    y_dot[1] = dynamics_->Acceleration(tau, y[0], y[1], region_);
    if (!tangent_) return;
    const double j21 = dynamics_->AccelerationPerDisplacement(tau, region_);
    const double j22 = dynamics_->AccelerationPerVelocity(tau, region_);
    for (int column = 2; column < kTangentStateSize; column += 2) {
      y_dot[column] = y[column + 1];
      y_dot[column + 1] = j21 * y[column] + j22 * y[column + 1];
    }
  }

  bool RootFunctions(double tau, const double* y, double* g, int count) const override {
    // CVODE's root finder can lose its bracket on the quantized plateau described above
    // and interpolate to tau = inf, then NaN, where it loops for ever (found by
    // tests/fuzz/fuzz_solvers: an acceleration root in quasi-static contact with a loose
    // rtol). Failing here ends the search with a solver failure instead of a hang that
    // no cancellation reaches (the token is polled between steps).
    if (!std::isfinite(tau)) return false;
    const double b = dynamics_->model().half_backlash_m;
    g[kUpperBoundaryRoot] = y[0] - b;
    g[kLowerBoundaryRoot] = y[0] + b;
    if (count > kBoundaryRootCount) {
      g[kVelocityRoot] = AwayFromZero(y[1]);
      g[kAccelerationRoot] = AwayFromZero(dynamics_->Acceleration(tau, y[0], y[1], region_));
      g[kJerkRoot] = AwayFromZero(dynamics_->Jerk(tau, y[0], y[1], region_));
    }
    return true;
  }

  // The power integrands F x' and c x'^2 of the region (the observer's WantsPower).
  void QuadratureRightHandSide(double tau, const double* y, double* q_dot) const override {
    q_dot[0] = dynamics_->Force(tau) * y[1];
    q_dot[1] = dynamics_->model().DampingIn(region_) * y[1] * y[1];
  }

  // [[0, 1], [da/dx, da/dv]], column major; with the tangent, the same block for each
  // column of Phi (J does not depend on the state: the model is linear in each region).
  void Jacobian(double tau, const double* /*y*/, double* jacobian) const override {
    const int n = size();
    for (int i = 0; i < n * n; ++i) jacobian[i] = 0.0;
    const double j21 = dynamics_->AccelerationPerDisplacement(tau, region_);
    const double j22 = dynamics_->AccelerationPerVelocity(tau, region_);
    for (int block = 0; block < n; block += 2) {
      // Column `block` (d/d of the block's first component), then the next column.
      jacobian[block * n + block + 1] = j21;
      jacobian[(block + 1) * n + block] = 1.0;
      jacobian[(block + 1) * n + block + 1] = j22;
    }
  }

 private:
  const MeshDynamics* dynamics_;
  const bool tangent_;
  Region region_ = Region::kFreeFlight;
};

std::vector<double> AbsoluteTolerance(const Model& model, const CvodeOptions& options,
                                      bool tangent) {
  // The tolerance on v is the one on x times w_n, so that both components of the
  // contact oscillation x = A sin(w_n t), v = A w_n cos(w_n t) are weighted alike.
  const double x = options.absolute_tolerance_m;
  const double wn = model.NaturalFrequency();
  if (!tangent) return {x, x * wn};
  // Phi = d(x, v)/d(x0, v0) is out of the error test (CvodeIntegrator): in each region
  // the equation is linear, so Phi obeys the state's own equation without its forcing,
  // and the steps that hold (x, v) to its tolerances hold Phi to a like share of it
  // (floquet_test: ln|mu| within 1e-8 of the closed forms', 1e-7 with Phi in the
  // test). In the test, Phi made five of the paper's six steady states take 1.2 to 2.8
  // times the right-hand sides they take now (the non-impact GSLD case most: there Phi,
  // not the state, set the steps); the sixth, GSLD 0.5, takes 6 % more now, since the
  // state's own test is no longer diluted (a weighted RMS over 6 components held it to
  // sqrt(3) times its tolerance where Phi's errors were small). cost_budget_test counts.
  const double untested = std::numeric_limits<double>::infinity();
  return {x, x * wn, untested, untested, untested, untested};
}

Matrix2 TransitionOf(const StateBuffer& y) { return {y[2], y[4], y[3], y[5]}; }

class CvodePropagator final : public Propagator {
 public:
  CvodePropagator(const Model& model, const CvodeOptions& options)
      : model_(model), dynamics_(model), schedule_(model), options_(options),
        period_(model.Period()),
        systems_{MeshSystem(&dynamics_, false), MeshSystem(&dynamics_, true)} {
    integrators_[0] = std::make_unique<CvodeIntegrator>(&systems_[0], 2, options,
                                                        AbsoluteTolerance(model, options, false));
    active_ = integrators_[0].get();
    statistics_.steps = 0;
    statistics_.rhs_evaluations = 0;
    statistics_.root_returns = 0;
  }

  // A rectangular-wave stiffness jumps in time: the stretch is integrated piece by piece
  // between its switches, CVODE restarted at each with the new levels.
  RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                     PhaseState* phase_state, PropagationObserver* observer,
                     const CancellationToken* cancel) override {
    if (!schedule_.active()) {
      return AdvancePiece(period_index, tau_begin, tau_end, phase_state, observer, cancel);
    }
    double begin = tau_begin;
    std::vector<double> ends = schedule_.SwitchesIn(tau_begin, tau_end);
    ends.push_back(tau_end);
    for (const double end : ends) {
      dynamics_.FreezeStiffness(schedule_.LevelAt(+1, begin), schedule_.LevelAt(-1, begin));
      const RunOutcome outcome =
          AdvancePiece(period_index, begin, end, phase_state, observer, cancel);
      if (outcome != RunOutcome::kCompleted) return outcome;
      begin = end;
    }
    return RunOutcome::kCompleted;
  }
  const SolverStatistics& statistics() const override { return statistics_; }
  std::string failure_message() const override { return active_->failure(); }

 private:
  RunOutcome AdvancePiece(std::int64_t period_index, double tau_begin, double tau_end,
                          PhaseState* phase_state, PropagationObserver* observer,
                          const CancellationToken* cancel);
  // One Advance: the stretch, where it is and what it reports to.
  struct Stretch {
    double time_origin = 0.0;
    double tau_end = 0.0;
    PhaseState* phase_state = nullptr;
    PropagationObserver* observer = nullptr;
    bool want_critical = false;
    CvodePoint previous;  // the last point reached
    StateBuffer previous_state{};  // all of it, Phi included
    double arc_start = 0.0;
    int arcs_without_progress = 0;
    std::int64_t steps_at_start = 0;
  };
  enum class StepOutcome { kContinue, kDone, kFailed };

  StepOutcome TakeStep(Stretch* stretch);
  // A switch inside the step that ended at `reached`, found by CVODE's root finder or
  // by the grazing check; false on a failure.
  bool LocateSwitch(const Stretch& stretch, const CvodePoint& reached,
                    CvodeIntegrator::StepResult result, std::optional<CvodeSwitch>* event,
                    std::array<int, kAllRootCount>* critical_found);
  bool DeliverSamples(const Stretch& stretch, double window_start, double bound);
  bool DeliverQuadrature(const Stretch& stretch, double window_start, double bound);
  void ReportCriticalRoots(const Stretch& stretch, const CvodePoint& reached,
                           const std::array<int, kAllRootCount>& critical_found) const;
  // Closes the arc at the switch, changes the region and restarts (or ends the stretch).
  StepOutcome TakeSwitch(Stretch* stretch, const CvodeSwitch& event);
  // False when the arc's power integrals cannot be read.
  bool FinishStretch(Stretch* stretch);
  bool ReportPower(const Stretch& stretch, double tau_end);

  Sample SampleAt(const Stretch& stretch, const CvodePoint& p, Region region) const {
    return MakeSample(model_, stretch.time_origin + p.tau, region, p.x, p.v,
                      dynamics_.Acceleration(p.tau, p.x, p.v, region));
  }
  std::string Where(const Stretch& stretch, double tau) const {
    std::ostringstream text;
    text.precision(12);
    text << " at t = " << stretch.time_origin + tau << " s";
    return text.str();
  }
  StepOutcome Fail(const std::string& what);
  bool PublishStatistics();
  // Selects the integrator without or with the variational equations; false when it
  // cannot be set up.
  bool UseTangent(bool tangent);
  void SetRegion(Region region);
  StateBuffer RestartState(const State& state) const;
  // The arc's transition read from the dense output at the switch, then the saltation:
  // S = I + (f+ - f-) n^T / (n^T f-), f the vector field, n = (1, 0): the jump of the
  // acceleration over v (only the damping jumps across x = +-b).
  bool ReportSwitchTangent(const CvodePoint& at, Region before, Region after,
                           PropagationObserver* observer);

  Model model_;
  MeshDynamics dynamics_;
  MeshSchedule schedule_;
  CvodeOptions options_;
  double period_;
  // [0]: (x, v); [1]: with the variational equations, made on first use.
  MeshSystem systems_[2];
  std::unique_ptr<CvodeIntegrator> integrators_[2];
  CvodeIntegrator* active_ = nullptr;
  MeshSystem* system_ = &systems_[0];
  SolverStatistics statistics_;
};

CvodePropagator::StepOutcome CvodePropagator::Fail(const std::string& what) {
  if (!what.empty()) active_->set_failure(what);
  // Counters are best effort here: the failure being reported matters more.
  const std::string failure = active_->failure();
  static_cast<void>(PublishStatistics());
  active_->set_failure(failure);
  return StepOutcome::kFailed;
}

bool CvodePropagator::PublishStatistics() {
  std::int64_t steps = 0, rhs = 0;
  for (const auto& integrator : integrators_) {
    std::int64_t s = 0, r = 0;
    if (integrator != nullptr && !integrator->Counters(&s, &r)) return false;
    steps += s;
    rhs += r;
  }
  statistics_.steps = steps;
  statistics_.rhs_evaluations = rhs;
  return true;
}

bool CvodePropagator::UseTangent(bool tangent) {
  const int which = tangent ? 1 : 0;
  if (integrators_[which] == nullptr) {
    integrators_[which] = std::make_unique<CvodeIntegrator>(
        &systems_[which], systems_[which].size(), options_,
        AbsoluteTolerance(model_, options_, tangent));
  }
  active_ = integrators_[which].get();
  system_ = &systems_[which];
  return active_->ready();
}

void CvodePropagator::SetRegion(Region region) {
  for (MeshSystem& system : systems_) system.set_region(region);
}

// The state to restart from: (x, v) and, with the tangent, Phi = I.
StateBuffer CvodePropagator::RestartState(const State& state) const {
  return {state.x_m, state.v_m_s, 1.0, 0.0, 0.0, 1.0};
}

RunOutcome CvodePropagator::AdvancePiece(std::int64_t period_index, double tau_begin,
                                         double tau_end, PhaseState* phase_state,
                                         PropagationObserver* observer,
                                         const CancellationToken* cancel) {
  const bool tangent = observer != nullptr && observer->WantsTangent();
  if (!UseTangent(tangent)) return RunOutcome::kSolverFailure;  // failure() says why
  const bool power = observer != nullptr && observer->WantsPower();
  if (!active_->UseQuadratures(power ? kPowerQuadratures : 0)) {
    Fail("");
    return RunOutcome::kSolverFailure;
  }
  Stretch stretch;
  stretch.time_origin = static_cast<double>(period_index) * period_;
  stretch.tau_end = tau_end;
  stretch.phase_state = phase_state;
  stretch.observer = observer;
  stretch.want_critical = observer != nullptr && observer->WantsCriticalPoints();
  stretch.previous = {tau_begin, phase_state->state.x_m, phase_state->state.v_m_s};
  stretch.arc_start = tau_begin;

  SetRegion(phase_state->region);
  const StateBuffer y = RestartState(phase_state->state);
  stretch.previous_state = y;
  std::int64_t rhs = 0;
  if (!active_->UseRootCount(stretch.want_critical ? kAllRootCount : kBoundaryRootCount) ||
      !active_->Restart(tau_begin, tau_end, y.data()) ||
      !active_->Counters(&stretch.steps_at_start, &rhs)) {
    Fail("");
    return RunOutcome::kSolverFailure;
  }
  if (stretch.want_critical && observer != nullptr) {  // want_critical implies an observer
    observer->OnCriticalPoint(CriticalKind::kArcStart,
                              SampleAt(stretch, stretch.previous, system_->region()), false);
  }
  for (;;) {
    if (IsCancelled(cancel)) {
      static_cast<void>(PublishStatistics());
      return RunOutcome::kCancelled;
    }
    const StepOutcome outcome = TakeStep(&stretch);
    if (outcome == StepOutcome::kFailed) return RunOutcome::kSolverFailure;
    if (outcome == StepOutcome::kDone) break;
  }
  if (!PublishStatistics()) {
    Fail("");
    return RunOutcome::kSolverFailure;
  }
  return RunOutcome::kCompleted;
}

CvodePropagator::StepOutcome CvodePropagator::TakeStep(Stretch* stretch) {
  StateBuffer y{};
  double tau_reached = stretch->previous.tau;
  const CvodeIntegrator::StepResult result =
      active_->Step(stretch->tau_end, &tau_reached, y.data());
  if (result == CvodeIntegrator::StepResult::kFailure) {
    return Fail(active_->failure() + Where(*stretch, stretch->previous.tau));
  }
  std::int64_t steps = 0, rhs = 0;
  if (!active_->Counters(&steps, &rhs)) return Fail("");
  if (steps - stretch->steps_at_start > options_.max_steps_per_period) {
    return Fail("CVODE: more than " + std::to_string(options_.max_steps_per_period) +
                " steps in one forcing period (max_steps_per_period)" +
                Where(*stretch, tau_reached));
  }
  const CvodePoint reached{tau_reached, y[0], y[1]};
  std::optional<CvodeSwitch> event;
  std::array<int, kAllRootCount> critical_found{};  // CVODE root directions, 0 = none
  if (!LocateSwitch(*stretch, reached, result, &event, &critical_found)) {
    return Fail(active_->failure() + Where(*stretch, reached.tau));
  }
  const double arc_bound = event.has_value() ? event->at.tau : reached.tau;
  if (!DeliverSamples(*stretch, stretch->previous.tau, arc_bound) ||
      !DeliverQuadrature(*stretch, stretch->previous.tau, arc_bound)) {
    return Fail(active_->failure() + Where(*stretch, arc_bound));
  }
  if (stretch->want_critical) ReportCriticalRoots(*stretch, reached, critical_found);
  if (event.has_value()) return TakeSwitch(stretch, *event);
  stretch->previous = reached;
  stretch->previous_state = y;
  if (result == CvodeIntegrator::StepResult::kStopTime) {
    if (!FinishStretch(stretch)) return Fail(active_->failure() + Where(*stretch, stretch->tau_end));
    return StepOutcome::kDone;
  }
  return StepOutcome::kContinue;
}

bool CvodePropagator::LocateSwitch(const Stretch& stretch, const CvodePoint& reached,
                                   CvodeIntegrator::StepResult result,
                                   std::optional<CvodeSwitch>* event,
                                   std::array<int, kAllRootCount>* critical_found) {
  auto interpolate = [this](double tau, CvodePoint* p) {
    StateBuffer y{};
    if (!active_->Interpolate(tau, y.data())) return false;
    *p = {tau, y[0], y[1]};
    return true;
  };
  if (!FindGrazingCrossing(system_->region(), model_.half_backlash_m, stretch.previous, reached,
                           interpolate, event)) {
    return false;
  }
  if (result != CvodeIntegrator::StepResult::kRoot) return true;
  ++statistics_.root_returns;
  std::array<int, kAllRootCount> roots{};
  if (!active_->RootDirections(roots.data())) return false;
  if (event->has_value()) return true;  // the grazing crossing comes first
  for (int root : {kUpperBoundaryRoot, kLowerBoundaryRoot}) {
    if (roots[root] == 0) continue;
    const Region next = RegionAfterCrossing(system_->region(), root, roots[root]);
    if (next == system_->region()) continue;  // not a switch: ignore
    *event = CvodeSwitch{reached, next, root == kUpperBoundaryRoot ? +1 : -1};
  }
  const int root_count = stretch.want_critical ? kAllRootCount : kBoundaryRootCount;
  for (int root = kVelocityRoot; root < root_count; ++root) (*critical_found)[root] = roots[root];
  return true;
}

// Samples wanted in [.., bound), from the dense output of the current step, whose window
// starts at window_start.
bool CvodePropagator::DeliverSamples(const Stretch& stretch, double window_start, double bound) {
  PropagationObserver* observer = stretch.observer;
  if (observer == nullptr) return true;
  for (;;) {
    const double t = observer->NextSampleTime();
    const double tau = t - stretch.time_origin;
    if (!(tau < bound)) return true;  // also ends on +inf
    // A sample time that rounds to just before the window (at a period start) is taken
    // at the window start: they differ by an ulp.
    StateBuffer y{};
    const double at = std::max(tau, window_start);
    if (!active_->Interpolate(at, y.data())) return false;
    const Region region = system_->region();
    observer->OnSample(
        MakeSample(model_, t, region, y[0], y[1], dynamics_.Acceleration(at, y[0], y[1], region)));
  }
}

// The quadrature nodes of [window_start, bound], one step of the current region, from
// the step's dense output (accurate to the integrator's tolerances).
bool CvodePropagator::DeliverQuadrature(const Stretch& stretch, double window_start, double bound) {
  PropagationObserver* observer = stretch.observer;
  if (observer == nullptr || !observer->WantsQuadrature()) return true;
  bool ok = true;
  const Region region = system_->region();
  ForEachQuadratureNode(window_start, bound, QuadraturePiece(model_), [&](double tau, double w) {
    StateBuffer y{};
    if (!ok || !(ok = active_->Interpolate(tau, y.data()))) return;
    observer->OnQuadratureNode(region, tau, w, y[0], y[1]);
  });
  return ok;
}

// The arc's power integrals: CVODE's quadratures restart at zero with the arc, so their
// value at its end is the arc's.
bool CvodePropagator::ReportPower(const Stretch& stretch, double tau_end) {
  if (stretch.observer == nullptr || !stretch.observer->WantsPower()) return true;
  double q[kPowerQuadratures] = {0.0, 0.0};
  if (!active_->QuadraturesAt(tau_end, q)) return false;
  stretch.observer->OnPower(q[0], q[1]);
  return true;
}

void CvodePropagator::ReportCriticalRoots(const Stretch& stretch, const CvodePoint& reached,
                                          const std::array<int, kAllRootCount>& found) const {
  static constexpr CriticalKind kKinds[] = {CriticalKind::kXExtremum, CriticalKind::kVExtremum,
                                            CriticalKind::kAExtremum};
  for (int root = kVelocityRoot; root < kAllRootCount; ++root) {
    if (found[root] == 0) continue;
    // CVODE reports -1 where the root function decreases: its integral peaks.
    stretch.observer->OnCriticalPoint(kKinds[root - kVelocityRoot],
                                      SampleAt(stretch, reached, system_->region()), found[root] < 0);
  }
}

CvodePropagator::StepOutcome CvodePropagator::TakeSwitch(Stretch* stretch,
                                                         const CvodeSwitch& event) {
  PropagationObserver* observer = stretch->observer;
  const Region old_region = system_->region();
  CvodePoint at = event.at;
  at.x = event.boundary_side * model_.half_backlash_m;
  ++statistics_.segments;
  if (!ReportPower(*stretch, at.tau)) return Fail(active_->failure() + Where(*stretch, at.tau));
  if (observer != nullptr) {
    observer->OnArc(old_region, stretch->time_origin + stretch->arc_start,
                    stretch->time_origin + at.tau);
    if (observer->WantsTangent() && !ReportSwitchTangent(at, old_region, event.next, observer)) {
      return Fail(active_->failure() + Where(*stretch, at.tau));
    }
  }
  const bool at_end = stretch->tau_end - at.tau <= kNegligibleRemainder * std::abs(stretch->tau_end);
  if (observer != nullptr && stretch->want_critical) {
    observer->OnCriticalPoint(CriticalKind::kArcEnd, SampleAt(*stretch, at, old_region), false);
    // At the very end the new arc starts in the next Advance(), which reports it.
    if (!at_end) {
      observer->OnCriticalPoint(CriticalKind::kArcStart, SampleAt(*stretch, at, event.next), false);
    }
  }
  if (observer != nullptr) {
    ContactEvent contact;
    contact.t_s = stretch->time_origin + at.tau;
    contact.side = event.boundary_side > 0 ? ContactSide::kDriving : ContactSide::kDriven;
    contact.transition =
        SideSign(event.next) != 0 ? ContactTransition::kEnter : ContactTransition::kLeave;
    contact.v_m_s = at.v;
    observer->OnContactEvent(contact);
  }
  stretch->phase_state->state = {at.x, at.v};
  stretch->phase_state->region = event.next;
  SetRegion(event.next);

  stretch->arcs_without_progress = at.tau > stretch->arc_start ? 0 : stretch->arcs_without_progress + 1;
  if (stretch->arcs_without_progress > kMaxArcsWithoutProgress) {
    return Fail("region switching made no progress" + Where(*stretch, at.tau));
  }
  stretch->arc_start = at.tau;
  stretch->previous = at;
  stretch->previous_state = RestartState({at.x, at.v});
  if (at_end) return StepOutcome::kDone;
  const StateBuffer y = RestartState({at.x, at.v});
  if (!active_->Restart(at.tau, stretch->tau_end, y.data())) {
    return Fail(active_->failure() + Where(*stretch, at.tau));
  }
  return StepOutcome::kContinue;
}

bool CvodePropagator::ReportSwitchTangent(const CvodePoint& at, Region before, Region after,
                                          PropagationObserver* observer) {
  StateBuffer y{};
  if (!active_->Interpolate(at.tau, y.data())) return false;
  ScaledMatrix2 transition{TransitionOf(y), 0.0};
  transition.Normalize();
  observer->OnArcTransition(transition);
  const double jump = dynamics_.Acceleration(at.tau, at.x, at.v, after) -
                      dynamics_.Acceleration(at.tau, at.x, at.v, before);
  // At v = 0 (grazing) the quotient is undefined; its limit for this model is the
  // damping formula, which the exact solver uses throughout.
  observer->OnSaltation(at.v != 0.0 ? Matrix2{1.0, 0.0, jump / at.v, 1.0}
                                    : DampingSaltation(dynamics_.model().DampingIn(before),
                                                       dynamics_.model().DampingIn(after),
                                                       model_.mass_kg));
  return true;
}

// The last arc, cut by the end of the stretch rather than by a switch.
bool CvodePropagator::FinishStretch(Stretch* stretch) {
  const CvodePoint& last = stretch->previous;
  stretch->phase_state->state = {last.x, last.v};
  ++statistics_.segments;
  if (!ReportPower(*stretch, stretch->tau_end)) return false;
  if (stretch->observer != nullptr) {
    stretch->observer->OnArc(system_->region(), stretch->time_origin + stretch->arc_start,
                             stretch->time_origin + stretch->tau_end);
    if (stretch->observer->WantsTangent()) {
      ScaledMatrix2 transition{TransitionOf(stretch->previous_state), 0.0};
      transition.Normalize();
      stretch->observer->OnArcTransition(transition);
    }
  }
  if (stretch->want_critical && stretch->observer != nullptr) {  // the first implies the second
    stretch->observer->OnCriticalPoint(CriticalKind::kArcEnd,
                                       SampleAt(*stretch, last, system_->region()), false);
  }
  return true;
}

}  // namespace

std::unique_ptr<Propagator> MakeCvodePropagator(const Model& model, const CvodeOptions& options) {
  return std::make_unique<CvodePropagator>(model, options);
}

}  // namespace gearrattle::core::internal

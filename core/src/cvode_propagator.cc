// The numerical solver: SUNDIALS CVODE on the first-order system [x' = v, v' = a], with
// the region (free flight or contact on either side) held in the callbacks' user data
// and switched at the roots of x -+ b (the "cvRocket" pattern: one smooth RHS per mode,
// events between modes, a restart at every event). The physics is in MeshDynamics
// (mesh_dynamics.h); this file is only the integration and event logic.
//
// Every SUNDIALS call of the project is in this file, so that a move to SUNDIALS v7
// (SUNComm in sundials::Context, SUNContext_PushErrHandler instead of
// CVodeSetErrHandlerFn, sunrealtype everywhere) touches one place.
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
//  - near-grazing crossings are not lost. CVODE's root finder tests the signs of the
//    root functions at the ends of each step, so a turning point that pokes just past a
//    boundary inside one step (a double root) goes unseen, and the step can be long:
//    in free flight under non-linear damping x'' = F / m is smooth at the forcing
//    frequency and CVODE's steps grow to 0.2-0.4 ms, long enough to step over a
//    contact that reaches 1 % of b past the boundary. After every step the dense
//    output is therefore checked for a turning point of x beyond the boundary it
//    approaches (the same idea as the exact solver's cut at every zero of v).
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include "bracketed_root.h"
#include "mesh_dynamics.h"
#include "propagator.h"

namespace gearrattle::core::internal {
namespace {

static_assert(std::is_same_v<sunrealtype, double>,
              "the propagator assumes SUNDIALS built with double precision");

constexpr sunindextype kStateSize = 2;  // (x, v)

// Root functions: the two boundaries always, the extrema of x, v and a on request.
constexpr int kUpperBoundaryRoot = 0;  // x - b
constexpr int kLowerBoundaryRoot = 1;  // x + b
constexpr int kVelocityRoot = 2;       // v    -> extremum of x
constexpr int kAccelerationRoot = 3;   // a    -> extremum of v
constexpr int kJerkRoot = 4;           // jerk -> extremum of a
constexpr int kBoundaryRootCount = 2;
constexpr int kAllRootCount = 5;

// Same guard as the exact solver: a switching loop that makes no progress in time is a
// bug or a degenerate input, never a physical motion (contact phases last ~pi / w_d).
constexpr int kMaxArcsWithoutProgress = 64;

// A switch closer than this to tau_end (relative to tau_end) ends the Advance: CVODE
// refuses to start an integration over an interval of a few ulps (CV_TOO_CLOSE), and
// the motion over it is below the resolution of the state anyway.
constexpr double kNegligibleRemainder = 16.0 * std::numeric_limits<double>::epsilon();

// The grazing check skips a step whose turning point cannot reach the boundary: with
// v monotone through the turning point (a keeps its sign there), the distance covered
// from either end of the step to the turning point is at most |v_end| h. The factor 2
// allows for a v that is not quite monotone over a long step.
constexpr double kGrazingMargin = 2.0;

// ---------------------------------------------------------------------------------
// RAII for the SUNDIALS objects. Destruction order matters (CVODE memory before the
// solvers and vectors it points to, the context last); it follows from the order of
// the members in CvodePropagator.

struct CvodeMemoryDeleter {
  void operator()(void* memory) const { CVodeFree(&memory); }
};
struct NVectorDeleter {
  void operator()(N_Vector vector) const { N_VDestroy(vector); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix matrix) const { SUNMatDestroy(matrix); }
};
struct LinearSolverDeleter {
  // The returned flag cannot be acted upon in a destructor.
  void operator()(SUNLinearSolver solver) const { static_cast<void>(SUNLinSolFree(solver)); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver solver) const {
    static_cast<void>(SUNNonlinSolFree(solver));
  }
};

using CvodeMemory = std::unique_ptr<void, CvodeMemoryDeleter>;
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using NonlinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;

// ---------------------------------------------------------------------------------
// Callbacks. The region is in the user data, read by the RHS, the root functions and
// the Jacobian alike, so they always describe the same mode; only the propagator
// changes it, at events, followed by a restart.

struct CallbackData {
  const MeshDynamics* dynamics = nullptr;
  Region region = Region::kFreeFlight;
  bool critical_roots = false;  // roots 2..4 active
};

const CallbackData& DataOf(void* user_data) { return *static_cast<const CallbackData*>(user_data); }

int RightHandSide(sunrealtype tau, N_Vector y, N_Vector y_dot, void* user_data) {
  const CallbackData& data = DataOf(user_data);
  const sunrealtype* state = N_VGetArrayPointer(y);
  sunrealtype* rate = N_VGetArrayPointer(y_dot);
  rate[0] = state[1];
  rate[1] = data.dynamics->Acceleration(tau, state[0], state[1], data.region);
  return 0;
}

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

int RootFunctions(sunrealtype tau, N_Vector y, sunrealtype* g, void* user_data) {
  // CVODE's root finder can lose its bracket on the quantized plateau described above
  // and interpolate to tau = inf, then NaN, where it loops for ever (found by
  // tests/fuzz/fuzz_solvers: an acceleration root in quasi-static contact with a loose
  // rtol). A non-zero return ends the search with CV_RTFUNC_FAIL: a solver failure
  // instead of a hang that no cancellation reaches (the token is polled between steps).
  if (!std::isfinite(tau)) return -1;
  const CallbackData& data = DataOf(user_data);
  const sunrealtype* state = N_VGetArrayPointer(y);
  const double b = data.dynamics->model().half_backlash_m;
  g[kUpperBoundaryRoot] = state[0] - b;
  g[kLowerBoundaryRoot] = state[0] + b;
  if (data.critical_roots) {
    g[kVelocityRoot] = AwayFromZero(state[1]);
    g[kAccelerationRoot] =
        AwayFromZero(data.dynamics->Acceleration(tau, state[0], state[1], data.region));
    g[kJerkRoot] = AwayFromZero(data.dynamics->Jerk(tau, state[0], state[1], data.region));
  }
  return 0;
}

// Analytic Jacobian [[0, 1], [da/dx, da/dv]] for BDF's Newton iteration (column major).
int DenseJacobian(sunrealtype tau, N_Vector /*y*/, N_Vector /*f_y*/, SUNMatrix jacobian,
                  void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
  const CallbackData& data = DataOf(user_data);
  sunrealtype* per_x = SUNDenseMatrix_Column(jacobian, 0);
  sunrealtype* per_v = SUNDenseMatrix_Column(jacobian, 1);
  if (per_x == nullptr || per_v == nullptr) return -1;
  per_x[0] = 0.0;
  per_x[1] = data.dynamics->AccelerationPerDisplacement(tau, data.region);
  per_v[0] = 1.0;
  per_v[1] = data.dynamics->AccelerationPerVelocity(tau, data.region);
  return 0;
}

// CVODE reports errors and warnings here instead of printing them to stderr. The last
// error is kept for failure_message(); warnings (CV_WARNING, e.g. "t + h = t") are
// dropped, so that a stale warning is never quoted as the reason of a later failure.
void RecordCvodeMessage(int error_code, const char* module, const char* function,
                        char* message, void* user_data) {
  if (error_code >= 0) return;
  auto* record = static_cast<std::string*>(user_data);
  std::ostringstream text;
  text << (module != nullptr ? module : "CVODE") << "::"
       << (function != nullptr ? function : "?") << " (" << error_code
       << "): " << (message != nullptr ? message : "");
  *record = text.str();
}

std::string FlagName(int flag) {
  // CVodeGetReturnFlagName returns a malloc'ed string.
  std::unique_ptr<char, decltype(&std::free)> name(CVodeGetReturnFlagName(flag), &std::free);
  return name != nullptr ? std::string(name.get()) : std::to_string(flag);
}

// ---------------------------------------------------------------------------------
// Region logic, free of SUNDIALS.

// The region entered when x crosses boundary `root` (kUpperBoundaryRoot: +b,
// kLowerBoundaryRoot: -b) in `direction` (+1: x increasing) from `region`; `region`
// itself when the crossing is not a switch (x + b while in driving contact, say).
Region RegionAfterCrossing(Region region, int root, int direction) {
  switch (region) {
    case Region::kFreeFlight:
      if (root == kUpperBoundaryRoot && direction > 0) return Region::kDrivingContact;
      if (root == kLowerBoundaryRoot && direction < 0) return Region::kDrivenContact;
      return region;
    case Region::kDrivingContact:
      return (root == kUpperBoundaryRoot && direction < 0) ? Region::kFreeFlight : region;
    case Region::kDrivenContact:
      return (root == kLowerBoundaryRoot && direction > 0) ? Region::kFreeFlight : region;
  }
  return region;
}

// A point of the motion inside the current period.
struct Point {
  double tau = 0.0;
  double x = 0.0;
  double v = 0.0;
};

// A region switch located inside the last step.
struct Switch {
  Point at;  // x not yet snapped
  Region next = Region::kFreeFlight;
  int boundary_side = 0;  // +1: x = +b, -1: x = -b
};

// A boundary the motion can cross from its region: x = boundary, approached from the
// side given by `direction` (+1: from below, x increasing; -1: from above).
struct Approach {
  double boundary = 0.0;
  int direction = 0;
  int root = 0;
};

int Approaches(Region region, double b, std::array<Approach, 2>* approaches) {
  switch (region) {
    case Region::kFreeFlight:
      (*approaches)[0] = {b, +1, kUpperBoundaryRoot};
      (*approaches)[1] = {-b, -1, kLowerBoundaryRoot};
      return 2;
    case Region::kDrivingContact:
      (*approaches)[0] = {b, -1, kUpperBoundaryRoot};
      return 1;
    case Region::kDrivenContact:
      (*approaches)[0] = {-b, +1, kLowerBoundaryRoot};
      return 1;
  }
  return 0;
}

// ---------------------------------------------------------------------------------

class CvodePropagator final : public Propagator {
 public:
  CvodePropagator(const Model& model, const CvodeOptions& options);
  CvodePropagator(const CvodePropagator&) = delete;
  CvodePropagator& operator=(const CvodePropagator&) = delete;

  RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                     PhaseState* phase_state, PropagationObserver* observer,
                     const CancellationToken* cancel) override;
  const SolverStatistics& statistics() const override { return statistics_; }
  std::string failure_message() const override { return failure_; }

 private:
  struct Counters {
    long steps = 0;
    long rhs_evaluations = 0;
  };

  // Creates and configures the SUNDIALS objects; false (with failure_ set) if any step
  // fails, after which every Advance() reports the failure.
  bool Setup();
  // False, with failure_ describing the call, if a SUNDIALS flag reports an error.
  bool Check(int flag, const char* call);
  bool CheckNotNull(const void* pointer, const char* call);
  // Number of root functions (2 or 5); re-registers them only when it changes.
  bool UseRootCount(int count);
  // Restarts the integration at tau from `state` in the region of callback_data_,
  // stopping at tau_end. CVodeReInit zeroes CVODE's counters; they are banked first.
  bool Restart(double tau, double tau_end, const State& state);
  bool LiveCounters(Counters* counters);
  bool PublishStatistics();
  // The dense output of the last step at tau (CVodeGetDky).
  bool Interpolate(double tau, Point* point);
  // A crossing inside [from, to] (one step, or part of one) that CVODE's sign test
  // cannot see: a turning point of x beyond the boundary it approaches.
  bool FindGrazingCrossing(const Point& from, const Point& to, std::optional<Switch>* found);

  RunOutcome Fail(const std::string& what);

  Model model_;
  MeshDynamics dynamics_;
  CvodeOptions options_;
  double period_;
  CallbackData callback_data_;
  std::string last_cvode_message_;

  // SUNDIALS objects, in construction order (destroyed in reverse).
  sundials::Context context_;
  NVectorPtr state_;
  NVectorPtr interpolated_;
  NVectorPtr absolute_tolerance_;
  MatrixPtr jacobian_;
  LinearSolverPtr linear_solver_;
  NonlinearSolverPtr nonlinear_solver_;
  CvodeMemory cvode_;

  bool ready_ = false;
  int root_count_ = 0;
  std::array<int, kAllRootCount> roots_found_{};
  Counters banked_;  // counters of integrations already restarted
  SolverStatistics statistics_;
  std::string failure_;
};

CvodePropagator::CvodePropagator(const Model& model, const CvodeOptions& options)
    : model_(model), dynamics_(model), options_(options), period_(model.Period()) {
  callback_data_.dynamics = &dynamics_;
  statistics_.steps = 0;
  statistics_.rhs_evaluations = 0;
  statistics_.root_returns = 0;
  ready_ = Setup();
}

bool CvodePropagator::Check(int flag, const char* call) {
  if (flag >= 0) return true;
  failure_ = std::string("CVODE: ") + call + " failed with " + FlagName(flag);
  if (!last_cvode_message_.empty()) failure_ += ": " + last_cvode_message_;
  return false;
}

bool CvodePropagator::CheckNotNull(const void* pointer, const char* call) {
  if (pointer != nullptr) return true;
  failure_ = std::string("CVODE: ") + call + " returned null (out of memory?)";
  return false;
}

bool CvodePropagator::Setup() {
  SUNContext context = context_;
  if (!CheckNotNull(context, "SUNContext_Create")) return false;
  state_.reset(N_VNew_Serial(kStateSize, context));
  interpolated_.reset(N_VNew_Serial(kStateSize, context));
  absolute_tolerance_.reset(N_VNew_Serial(kStateSize, context));
  if (!CheckNotNull(state_.get(), "N_VNew_Serial") ||
      !CheckNotNull(interpolated_.get(), "N_VNew_Serial") ||
      !CheckNotNull(absolute_tolerance_.get(), "N_VNew_Serial")) {
    return false;
  }
  N_VConst(0.0, state_.get());
  // The tolerance on v is the one on x times w_n, so that both components of the
  // contact oscillation x = A sin(w_n t), v = A w_n cos(w_n t) are weighted alike.
  sunrealtype* tolerance = N_VGetArrayPointer(absolute_tolerance_.get());
  tolerance[0] = options_.absolute_tolerance_m;
  tolerance[1] = options_.absolute_tolerance_m * model_.NaturalFrequency();

  const bool adams = options_.method == CvodeMethod::kAdams;
  cvode_.reset(CVodeCreate(adams ? CV_ADAMS : CV_BDF, context));
  if (!CheckNotNull(cvode_.get(), "CVodeCreate")) return false;
  void* cvode = cvode_.get();
  if (!Check(CVodeSetErrHandlerFn(cvode, RecordCvodeMessage, &last_cvode_message_),
             "CVodeSetErrHandlerFn") ||
      !Check(CVodeInit(cvode, RightHandSide, 0.0, state_.get()), "CVodeInit") ||
      !Check(CVodeSetUserData(cvode, &callback_data_), "CVodeSetUserData") ||
      !Check(CVodeSVtolerances(cvode, options_.relative_tolerance, absolute_tolerance_.get()),
             "CVodeSVtolerances") ||
      // Bounds the steps of one CVode call; in the one-step mode used here that is one,
      // so Advance() enforces the per-period budget itself (see there).
      !Check(CVodeSetMaxNumSteps(cvode, options_.max_steps_per_period), "CVodeSetMaxNumSteps")) {
    return false;
  }
  if (adams) {
    // Functional iteration: the system is not stiff between switches, and Adams with
    // fixed-point iteration needs no Jacobian.
    nonlinear_solver_.reset(SUNNonlinSol_FixedPoint(state_.get(), 0, context));
    if (!CheckNotNull(nonlinear_solver_.get(), "SUNNonlinSol_FixedPoint") ||
        !Check(CVodeSetNonlinearSolver(cvode, nonlinear_solver_.get()),
               "CVodeSetNonlinearSolver")) {
      return false;
    }
  } else {
    nonlinear_solver_.reset(SUNNonlinSol_Newton(state_.get(), context));
    jacobian_.reset(SUNDenseMatrix(kStateSize, kStateSize, context));
    if (!CheckNotNull(nonlinear_solver_.get(), "SUNNonlinSol_Newton") ||
        !CheckNotNull(jacobian_.get(), "SUNDenseMatrix")) {
      return false;
    }
    linear_solver_.reset(SUNLinSol_Dense(state_.get(), jacobian_.get(), context));
    if (!CheckNotNull(linear_solver_.get(), "SUNLinSol_Dense") ||
        !Check(CVodeSetNonlinearSolver(cvode, nonlinear_solver_.get()),
               "CVodeSetNonlinearSolver") ||
        !Check(CVodeSetLinearSolver(cvode, linear_solver_.get(), jacobian_.get()),
               "CVodeSetLinearSolver") ||
        !Check(CVodeSetJacFn(cvode, DenseJacobian), "CVodeSetJacFn")) {
      return false;
    }
  }
  return UseRootCount(kBoundaryRootCount);
}

bool CvodePropagator::UseRootCount(int count) {
  if (count == root_count_) return true;
  if (!Check(CVodeRootInit(cvode_.get(), count, RootFunctions), "CVodeRootInit") ||
      // Every restart after a switch sits exactly on a boundary (x is snapped to +-b),
      // so a root function that is zero at the start is the normal case, not a mistake.
      !Check(CVodeSetNoInactiveRootWarn(cvode_.get()), "CVodeSetNoInactiveRootWarn")) {
    return false;
  }
  root_count_ = count;
  callback_data_.critical_roots = count > kBoundaryRootCount;
  return true;
}

bool CvodePropagator::LiveCounters(Counters* counters) {
  return Check(CVodeGetNumSteps(cvode_.get(), &counters->steps), "CVodeGetNumSteps") &&
         Check(CVodeGetNumRhsEvals(cvode_.get(), &counters->rhs_evaluations),
               "CVodeGetNumRhsEvals");
}

bool CvodePropagator::PublishStatistics() {
  Counters live;
  if (!LiveCounters(&live)) return false;
  statistics_.steps = banked_.steps + live.steps;
  statistics_.rhs_evaluations = banked_.rhs_evaluations + live.rhs_evaluations;
  return true;
}

bool CvodePropagator::Restart(double tau, double tau_end, const State& state) {
  Counters live;
  if (!LiveCounters(&live)) return false;
  banked_.steps += live.steps;
  banked_.rhs_evaluations += live.rhs_evaluations;
  sunrealtype* y = N_VGetArrayPointer(state_.get());
  y[0] = state.x_m;
  y[1] = state.v_m_s;
  // The stop time is set again after every restart: CVODE clears it once reached, and
  // whether CVodeReInit keeps it differs between versions.
  return Check(CVodeReInit(cvode_.get(), tau, state_.get()), "CVodeReInit") &&
         Check(CVodeSetStopTime(cvode_.get(), tau_end), "CVodeSetStopTime");
}

bool CvodePropagator::Interpolate(double tau, Point* point) {
  if (!Check(CVodeGetDky(cvode_.get(), tau, 0, interpolated_.get()), "CVodeGetDky")) {
    return false;
  }
  const sunrealtype* y = N_VGetArrayPointer(interpolated_.get());
  *point = {tau, y[0], y[1]};
  return true;
}

bool CvodePropagator::FindGrazingCrossing(const Point& from, const Point& to,
                                          std::optional<Switch>* found) {
  found->reset();
  const double h = to.tau - from.tau;
  if (!(h > 0.0)) return true;
  std::array<Approach, 2> approaches;
  const int count = Approaches(callback_data_.region, model_.half_backlash_m, &approaches);
  for (int i = 0; i < count; ++i) {
    const Approach& approach = approaches[i];
    const int d = approach.direction;
    // Distance still to go before the crossing; positive on the region's side.
    auto distance = [&](double x) { return d * (approach.boundary - x); };
    const double distance_from = distance(from.x);
    const double distance_to = distance(to.x);
    // A turning point towards the boundary: moving towards it at the start, away (or
    // at rest) at the end. A step that ends beyond the boundary is CVODE's own root.
    if (!(d * from.v > 0.0 && d * to.v <= 0.0)) continue;
    if (!(distance_from > 0.0 && distance_to > 0.0)) continue;
    if (distance_from > kGrazingMargin * std::abs(from.v) * h ||
        distance_to > kGrazingMargin * std::abs(to.v) * h) {
      continue;
    }
    bool ok = true;
    auto velocity_at = [&](double tau) {
      Point p;
      ok = ok && Interpolate(tau, &p);
      return p.v;
    };
    const double tau_turn = FindSignChange(velocity_at, from.tau, to.tau, from.v, to.v,
                                           TimeTolerance(to.tau));
    Point turn;
    if (!ok || !Interpolate(tau_turn, &turn)) return false;
    const double distance_turn = distance(turn.x);
    if (!(distance_turn < 0.0)) continue;  // the turning point stays on this side
    auto distance_at = [&](double tau) {
      Point p;
      ok = ok && Interpolate(tau, &p);
      return distance(p.x);
    };
    const double tau_cross = FindSignChange(distance_at, from.tau, tau_turn, distance_from,
                                            distance_turn, TimeTolerance(tau_turn));
    Switch crossing;
    if (!ok || !Interpolate(tau_cross, &crossing.at)) return false;
    // Crossing the boundary in the direction of approach: x increasing when d = +1.
    crossing.next = RegionAfterCrossing(callback_data_.region, approach.root, d);
    crossing.boundary_side = approach.root == kUpperBoundaryRoot ? +1 : -1;
    if (!found->has_value() || crossing.at.tau < (*found)->at.tau) *found = crossing;
  }
  return true;
}

RunOutcome CvodePropagator::Fail(const std::string& what) {
  if (!what.empty()) failure_ = what;
  // Counters are best effort here: the failure being reported matters more.
  const std::string failure = failure_;
  static_cast<void>(PublishStatistics());
  failure_ = failure;
  return RunOutcome::kSolverFailure;
}

RunOutcome CvodePropagator::Advance(std::int64_t period_index, double tau_begin,
                                    double tau_end, PhaseState* phase_state,
                                    PropagationObserver* observer,
                                    const CancellationToken* cancel) {
  if (!ready_) return RunOutcome::kSolverFailure;  // failure_ says why Setup() failed
  const double time_origin = static_cast<double>(period_index) * period_;
  const bool want_critical = observer != nullptr && observer->WantsCriticalPoints();
  auto sample_of = [&](const Point& p, Region region) {
    return MakeSample(model_, time_origin + p.tau, region, p.x, p.v,
                      dynamics_.Acceleration(p.tau, p.x, p.v, region));
  };
  auto where = [&](double tau) {
    std::ostringstream text;
    text.precision(12);
    text << " at t = " << time_origin + tau << " s";
    return text.str();
  };

  last_cvode_message_.clear();
  callback_data_.region = phase_state->region;
  if (!UseRootCount(want_critical ? kAllRootCount : kBoundaryRootCount) ||
      !Restart(tau_begin, tau_end, phase_state->state)) {
    return Fail("");
  }
  const long steps_at_start = banked_.steps;

  // Samples wanted in [.., bound), from the dense output of the current step, whose
  // window starts at window_start.
  auto deliver_samples = [&](double window_start, double bound) -> bool {
    if (observer == nullptr) return true;
    for (;;) {
      const double t = observer->NextSampleTime();
      const double tau = t - time_origin;
      if (!(tau < bound)) return true;  // also ends on +inf
      // A sample time that rounds to just before the window (at a period start) is
      // taken at the window start: they differ by an ulp.
      Point p;
      if (!Interpolate(std::max(tau, window_start), &p)) return false;
      const Region region = callback_data_.region;
      observer->OnSample(MakeSample(model_, t, region, p.x, p.v,
                                    dynamics_.Acceleration(p.tau, p.x, p.v, region)));
    }
  };

  Point previous{tau_begin, phase_state->state.x_m, phase_state->state.v_m_s};
  double arc_start = tau_begin;
  int arcs_without_progress = 0;
  bool ended_on_switch = false;
  if (want_critical) {
    observer->OnCriticalPoint(CriticalKind::kArcStart, sample_of(previous, callback_data_.region),
                              false);
  }

  for (;;) {
    if (IsCancelled(cancel)) {
      static_cast<void>(PublishStatistics());
      return RunOutcome::kCancelled;
    }
    sunrealtype tau_reached = previous.tau;
    const int flag = CVode(cvode_.get(), tau_end, state_.get(), &tau_reached, CV_ONE_STEP);
    if (!Check(flag, "CVode")) return Fail(failure_ + where(previous.tau));
    Counters live;
    if (!LiveCounters(&live)) return Fail("");
    if (banked_.steps + live.steps - steps_at_start > options_.max_steps_per_period) {
      return Fail("CVODE: more than " + std::to_string(options_.max_steps_per_period) +
                  " steps in one forcing period (max_steps_per_period)" + where(tau_reached));
    }
    const sunrealtype* y = N_VGetArrayPointer(state_.get());
    const Point reached{tau_reached, y[0], y[1]};

    std::optional<Switch> event;
    if (!FindGrazingCrossing(previous, reached, &event)) return Fail(failure_ + where(reached.tau));
    const bool grazed = event.has_value();
    int critical_found[kAllRootCount] = {};  // CVODE root directions, 0 = none
    if (flag == CV_ROOT_RETURN) {
      ++statistics_.root_returns;
      if (!Check(CVodeGetRootInfo(cvode_.get(), roots_found_.data()), "CVodeGetRootInfo")) {
        return Fail(failure_ + where(reached.tau));
      }
      if (!grazed) {
        for (int root : {kUpperBoundaryRoot, kLowerBoundaryRoot}) {
          if (roots_found_[root] == 0) continue;
          const Region next =
              RegionAfterCrossing(callback_data_.region, root, roots_found_[root]);
          if (next == callback_data_.region) continue;  // not a switch: ignore
          event = Switch{reached, next, root == kUpperBoundaryRoot ? +1 : -1};
        }
        for (int root = kVelocityRoot; root < root_count_; ++root) {
          critical_found[root] = roots_found_[root];
        }
      }
    }

    const double arc_bound = event.has_value() ? event->at.tau : reached.tau;
    if (!deliver_samples(previous.tau, arc_bound)) return Fail(failure_ + where(arc_bound));
    if (want_critical) {
      static constexpr CriticalKind kKinds[] = {CriticalKind::kXExtremum,
                                                CriticalKind::kVExtremum,
                                                CriticalKind::kAExtremum};
      for (int root = kVelocityRoot; root < kAllRootCount; ++root) {
        if (critical_found[root] != 0) {
          // CVODE reports -1 where the root function decreases: its integral peaks.
          observer->OnCriticalPoint(kKinds[root - kVelocityRoot],
                                    sample_of(reached, callback_data_.region),
                                    critical_found[root] < 0);
        }
      }
    }

    if (!event.has_value()) {
      previous = reached;
      if (flag == CV_TSTOP_RETURN) break;
      continue;
    }

    // A switch: close the arc, snap to the boundary, change the mode, restart.
    const Region old_region = callback_data_.region;
    Point at = event->at;
    at.x = event->boundary_side * model_.half_backlash_m;
    ++statistics_.segments;
    if (observer != nullptr) {
      observer->OnArc(old_region, time_origin + arc_start, time_origin + at.tau);
    }
    const bool at_end = tau_end - at.tau <= kNegligibleRemainder * std::abs(tau_end);
    if (want_critical) {
      observer->OnCriticalPoint(CriticalKind::kArcEnd, sample_of(at, old_region), false);
      // At the very end the new arc starts in the next Advance(), which reports it.
      if (!at_end) {
        observer->OnCriticalPoint(CriticalKind::kArcStart, sample_of(at, event->next), false);
      }
    }
    if (observer != nullptr) {
      ContactEvent contact;
      contact.t_s = time_origin + at.tau;
      contact.side = event->boundary_side > 0 ? ContactSide::kDriving : ContactSide::kDriven;
      contact.transition = SideSign(event->next) != 0 ? ContactTransition::kEnter
                                                       : ContactTransition::kLeave;
      contact.v_m_s = at.v;
      observer->OnContactEvent(contact);
    }
    phase_state->state = {at.x, at.v};
    phase_state->region = event->next;
    callback_data_.region = event->next;

    arcs_without_progress = at.tau > arc_start ? 0 : arcs_without_progress + 1;
    if (arcs_without_progress > kMaxArcsWithoutProgress) {
      return Fail("region switching made no progress" + where(at.tau));
    }
    arc_start = at.tau;
    previous = at;
    if (at_end) {
      ended_on_switch = true;
      break;
    }
    if (!Restart(at.tau, tau_end, phase_state->state)) return Fail(failure_ + where(at.tau));
  }

  if (!ended_on_switch) {
    // The last arc, cut by the end of the stretch rather than by a switch.
    phase_state->state = {previous.x, previous.v};
    ++statistics_.segments;
    if (observer != nullptr) {
      observer->OnArc(callback_data_.region, time_origin + arc_start, time_origin + tau_end);
    }
    if (want_critical) {
      observer->OnCriticalPoint(CriticalKind::kArcEnd, sample_of(previous, callback_data_.region),
                                false);
    }
  }
  if (!PublishStatistics()) return Fail("");
  return RunOutcome::kCompleted;
}

}  // namespace

std::unique_ptr<Propagator> MakeCvodePropagator(const Model& model, const CvodeOptions& options) {
  return std::make_unique<CvodePropagator>(model, options);
}

}  // namespace gearrattle::core::internal

#include "cvode_integrator.h"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <type_traits>

namespace gearrattle::core::internal {
namespace {

static_assert(std::is_same_v<sunrealtype, double>,
              "the integrator assumes SUNDIALS built with double precision");

// RAII for the SUNDIALS objects. Destruction order matters (CVODE memory before the
// solvers and vectors it points to, the context last); it follows from the order of
// the members of Handles.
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

// The user data of every callback: the system, and the number of root functions in use
// (CVODE passes the root callback no count).
struct CallbackContext {
  const OdeSystem* system = nullptr;
  int root_count = 0;
  // The error test's tolerances, for ErrorWeights (with components out of the test).
  double relative_tolerance = 0.0;
  const std::vector<double>* absolute_tolerance = nullptr;
  double tested_weight_scale = 1.0;  // sqrt(components / components tested)
};

const OdeSystem& SystemOf(void* user_data) {
  return *static_cast<const CallbackContext*>(user_data)->system;
}

int RightHandSide(sunrealtype t, N_Vector y, N_Vector y_dot, void* user_data) {
  SystemOf(user_data).RightHandSide(t, N_VGetArrayPointer(y), N_VGetArrayPointer(y_dot));
  return 0;
}

int QuadratureRightHandSide(sunrealtype t, N_Vector y, N_Vector q_dot, void* user_data) {
  SystemOf(user_data).QuadratureRightHandSide(t, N_VGetArrayPointer(y),
                                               N_VGetArrayPointer(q_dot));
  return 0;
}

int RootFunctions(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
  // The system's own judgement (a non-finite t) ends the search with CV_RTFUNC_FAIL.
  const auto& context = *static_cast<const CallbackContext*>(user_data);
  return context.system->RootFunctions(t, N_VGetArrayPointer(y), g, context.root_count) ? 0
                                                                                        : -1;
}

// CVODE's CVEwtFn: -1 (CVODE stops with CV_ILL_INPUT, as with its own tolerances) when
// a weight is not positive.
int ErrorWeights(N_Vector y, N_Vector weights, void* user_data) {
  const auto& context = *static_cast<const CallbackContext*>(user_data);
  return TestedErrorWeights(N_VGetArrayPointer(y), *context.absolute_tolerance,
                            context.relative_tolerance, context.tested_weight_scale,
                            N_VGetArrayPointer(weights))
             ? 0
             : -1;
}

int DenseJacobian(sunrealtype t, N_Vector y, N_Vector /*f_y*/, SUNMatrix jacobian,
                  void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
  // SUNDIALS' dense matrices are column major, as OdeSystem::Jacobian writes.
  sunrealtype* data = SUNDenseMatrix_Data(jacobian);
  if (data == nullptr) return -1;
  SystemOf(user_data).Jacobian(t, N_VGetArrayPointer(y), data);
  return 0;
}

// CVODE reports errors and warnings here instead of printing them to stderr. The last
// error is kept for the failure text; warnings (CV_WARNING, e.g. "t + h = t") are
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

}  // namespace

bool TestedErrorWeights(const double* y, const std::vector<double>& atol, double rtol,
                        double tested_scale, double* weights) {
  for (std::size_t i = 0; i < atol.size(); ++i) {
    if (std::isinf(atol[i])) {
      weights[i] = std::numeric_limits<double>::min();
      continue;
    }
    weights[i] = tested_scale / (rtol * std::abs(y[i]) + atol[i]);
    if (!(weights[i] > 0.0 && std::isfinite(weights[i]))) return false;
  }
  return true;
}

struct CvodeIntegrator::Handles {
  Handles(const OdeSystem* system_in, int size) : system(system_in), state_size(size) {
    callbacks.system = system_in;
  }

  bool Check(int flag, const char* call) {
    if (flag >= 0) return true;
    failure = std::string("CVODE: ") + call + " failed with " + FlagName(flag);
    if (!last_message.empty()) failure += ": " + last_message;
    return false;
  }
  bool CheckNotNull(const void* pointer, const char* call) {
    if (pointer != nullptr) return true;
    failure = std::string("CVODE: ") + call + " returned null (out of memory?)";
    return false;
  }
  bool LiveCounters(long* live_steps, long* live_rhs) {
    return Check(CVodeGetNumSteps(cvode.get(), live_steps), "CVodeGetNumSteps") &&
           Check(CVodeGetNumRhsEvals(cvode.get(), live_rhs), "CVodeGetNumRhsEvals");
  }
  bool Setup(const CvodeOptions& options, const std::vector<double>& absolute_tolerance_in);
  bool SetupNonlinearSolver(bool adams);

  const OdeSystem* system;
  const sunindextype state_size;
  std::vector<double> absolute_tolerance;  // ErrorWeights reads it through callbacks
  CallbackContext callbacks;
  std::string last_message;
  std::string failure;
  bool ready = false;
  // Counters of integrations already restarted (CVodeReInit zeroes CVODE's own).
  std::int64_t banked_steps = 0;
  std::int64_t banked_rhs = 0;
  int quadrature_count = 0;  // in use; 0: CVODE's quadrature memory is freed

  // SUNDIALS objects, in construction order (destroyed in reverse).
  sundials::Context context;
  NVectorPtr state;
  NVectorPtr interpolated;
  NVectorPtr tolerance;
  NVectorPtr quadratures;
  MatrixPtr jacobian;
  LinearSolverPtr linear_solver;
  NonlinearSolverPtr nonlinear_solver;
  CvodeMemory cvode;
};

bool CvodeIntegrator::Handles::Setup(const CvodeOptions& options,
                                     const std::vector<double>& absolute_tolerance_in) {
  SUNContext sun_context = context;
  if (!CheckNotNull(sun_context, "SUNContext_Create")) return false;
  state.reset(N_VNew_Serial(state_size, sun_context));
  interpolated.reset(N_VNew_Serial(state_size, sun_context));
  tolerance.reset(N_VNew_Serial(state_size, sun_context));
  if (!CheckNotNull(state.get(), "N_VNew_Serial") ||
      !CheckNotNull(interpolated.get(), "N_VNew_Serial") ||
      !CheckNotNull(tolerance.get(), "N_VNew_Serial")) {
    return false;
  }
  N_VConst(0.0, state.get());
  absolute_tolerance = absolute_tolerance_in;
  std::copy(absolute_tolerance.begin(), absolute_tolerance.end(),
            N_VGetArrayPointer(tolerance.get()));
  const auto tested = std::count_if(absolute_tolerance.begin(), absolute_tolerance.end(),
                                    [](double atol) { return !std::isinf(atol); });
  const bool valid = tested > 0 && std::all_of(absolute_tolerance.begin(), absolute_tolerance.end(),
                                               [](double atol) { return atol > 0.0; });
  if (!valid) {
    failure = "CVODE: the absolute tolerances must be positive, at least one of them finite";
    return false;
  }
  callbacks.relative_tolerance = options.relative_tolerance;
  callbacks.absolute_tolerance = &absolute_tolerance;
  callbacks.tested_weight_scale =
      std::sqrt(static_cast<double>(state_size) / static_cast<double>(tested));
  const bool all_tested = tested == state_size;

  const bool adams = options.method == CvodeMethod::kAdams;
  cvode.reset(CVodeCreate(adams ? CV_ADAMS : CV_BDF, sun_context));
  if (!CheckNotNull(cvode.get(), "CVodeCreate")) return false;
  void* memory = cvode.get();
  if (!Check(CVodeSetErrHandlerFn(memory, RecordCvodeMessage, &last_message),
             "CVodeSetErrHandlerFn") ||
      !Check(CVodeInit(memory, RightHandSide, 0.0, state.get()), "CVodeInit") ||
      !Check(CVodeSetUserData(memory, &callbacks), "CVodeSetUserData") ||
      !(all_tested ? Check(CVodeSVtolerances(memory, options.relative_tolerance, tolerance.get()),
                           "CVodeSVtolerances")
                   : Check(CVodeWFtolerances(memory, ErrorWeights), "CVodeWFtolerances")) ||
      // Bounds the steps of one CVode call; in the one-step mode used here that is one,
      // so the propagator enforces the per-period budget itself.
      !Check(CVodeSetMaxNumSteps(memory, options.max_steps_per_period), "CVodeSetMaxNumSteps")) {
    return false;
  }
  return SetupNonlinearSolver(adams);
}

bool CvodeIntegrator::Handles::SetupNonlinearSolver(bool adams) {
  void* memory = cvode.get();
  SUNContext sun_context = context;
  if (adams) {
    // Functional iteration: the system is not stiff between switches, and Adams with
    // fixed-point iteration needs no Jacobian.
    nonlinear_solver.reset(SUNNonlinSol_FixedPoint(state.get(), 0, sun_context));
    return CheckNotNull(nonlinear_solver.get(), "SUNNonlinSol_FixedPoint") &&
           Check(CVodeSetNonlinearSolver(memory, nonlinear_solver.get()),
                 "CVodeSetNonlinearSolver");
  }
  nonlinear_solver.reset(SUNNonlinSol_Newton(state.get(), sun_context));
  jacobian.reset(SUNDenseMatrix(state_size, state_size, sun_context));
  if (!CheckNotNull(nonlinear_solver.get(), "SUNNonlinSol_Newton") ||
      !CheckNotNull(jacobian.get(), "SUNDenseMatrix")) {
    return false;
  }
  linear_solver.reset(SUNLinSol_Dense(state.get(), jacobian.get(), sun_context));
  return CheckNotNull(linear_solver.get(), "SUNLinSol_Dense") &&
         Check(CVodeSetNonlinearSolver(memory, nonlinear_solver.get()),
               "CVodeSetNonlinearSolver") &&
         Check(CVodeSetLinearSolver(memory, linear_solver.get(), jacobian.get()),
               "CVodeSetLinearSolver") &&
         Check(CVodeSetJacFn(memory, DenseJacobian), "CVodeSetJacFn");
}

CvodeIntegrator::CvodeIntegrator(const OdeSystem* system, int state_size,
                                 const CvodeOptions& options,
                                 const std::vector<double>& absolute_tolerance)
    : handles_(std::make_unique<Handles>(system, state_size)) {
  handles_->ready = handles_->Setup(options, absolute_tolerance);
}

CvodeIntegrator::~CvodeIntegrator() = default;

bool CvodeIntegrator::ready() const { return handles_->ready; }
const std::string& CvodeIntegrator::failure() const { return handles_->failure; }
void CvodeIntegrator::set_failure(std::string text) { handles_->failure = std::move(text); }

bool CvodeIntegrator::UseRootCount(int count) {
  Handles& h = *handles_;
  if (count == h.callbacks.root_count) return true;
  if (!h.Check(CVodeRootInit(h.cvode.get(), count, RootFunctions), "CVodeRootInit") ||
      // Every restart after a switch sits exactly on a boundary (x is snapped to +-b),
      // so a root function that is zero at the start is the normal case, not a mistake.
      !h.Check(CVodeSetNoInactiveRootWarn(h.cvode.get()), "CVodeSetNoInactiveRootWarn")) {
    return false;
  }
  h.callbacks.root_count = count;
  return true;
}

bool CvodeIntegrator::Restart(double t, double t_stop, const double* y) {
  Handles& h = *handles_;
  h.last_message.clear();
  long live_steps = 0, live_rhs = 0;
  if (!h.LiveCounters(&live_steps, &live_rhs)) return false;
  h.banked_steps += live_steps;
  h.banked_rhs += live_rhs;
  std::copy(y, y + h.state_size, N_VGetArrayPointer(h.state.get()));
  // The stop time is set again after every restart: CVODE clears it once reached, and
  // whether CVodeReInit keeps it differs between versions.
  if (!h.Check(CVodeReInit(h.cvode.get(), t, h.state.get()), "CVodeReInit") ||
      !h.Check(CVodeSetStopTime(h.cvode.get(), t_stop), "CVodeSetStopTime")) {
    return false;
  }
  if (h.quadrature_count == 0) return true;
  N_VConst(0.0, h.quadratures.get());
  return h.Check(CVodeQuadReInit(h.cvode.get(), h.quadratures.get()), "CVodeQuadReInit");
}

bool CvodeIntegrator::UseQuadratures(int count) {
  Handles& h = *handles_;
  if (count == h.quadrature_count) return true;
  if (h.quadrature_count != 0) {
    CVodeQuadFree(h.cvode.get());
    h.quadrature_count = 0;
  }
  if (count == 0) return true;
  h.quadratures.reset(N_VNew_Serial(count, h.context));
  if (!h.CheckNotNull(h.quadratures.get(), "N_VNew_Serial")) return false;
  N_VConst(0.0, h.quadratures.get());
  if (!h.Check(CVodeQuadInit(h.cvode.get(), QuadratureRightHandSide, h.quadratures.get()),
               "CVodeQuadInit")) {
    return false;
  }
  h.quadrature_count = count;
  return true;
}

bool CvodeIntegrator::QuadraturesAt(double t, double* q) {
  Handles& h = *handles_;
  if (!h.Check(CVodeGetQuadDky(h.cvode.get(), t, 0, h.quadratures.get()), "CVodeGetQuadDky")) {
    return false;
  }
  const sunrealtype* values = N_VGetArrayPointer(h.quadratures.get());
  std::copy(values, values + h.quadrature_count, q);
  return true;
}

CvodeIntegrator::StepResult CvodeIntegrator::Step(double t_stop, double* t_reached, double* y) {
  Handles& h = *handles_;
  const int flag = CVode(h.cvode.get(), t_stop, h.state.get(), t_reached, CV_ONE_STEP);
  if (!h.Check(flag, "CVode")) return StepResult::kFailure;
  const sunrealtype* state = N_VGetArrayPointer(h.state.get());
  std::copy(state, state + h.state_size, y);
  if (flag == CV_ROOT_RETURN) return StepResult::kRoot;
  if (flag == CV_TSTOP_RETURN) return StepResult::kStopTime;
  return StepResult::kStep;
}

bool CvodeIntegrator::RootDirections(int* directions) {
  return handles_->Check(CVodeGetRootInfo(handles_->cvode.get(), directions), "CVodeGetRootInfo");
}

bool CvodeIntegrator::Interpolate(double t, double* y) {
  Handles& h = *handles_;
  if (!h.Check(CVodeGetDky(h.cvode.get(), t, 0, h.interpolated.get()), "CVodeGetDky")) {
    return false;
  }
  const sunrealtype* values = N_VGetArrayPointer(h.interpolated.get());
  std::copy(values, values + h.state_size, y);
  return true;
}

bool CvodeIntegrator::Counters(std::int64_t* steps, std::int64_t* rhs_evaluations) {
  Handles& h = *handles_;
  long live_steps = 0, live_rhs = 0;
  if (!h.LiveCounters(&live_steps, &live_rhs)) return false;
  *steps = h.banked_steps + live_steps;
  *rhs_evaluations = h.banked_rhs + live_rhs;
  return true;
}

}  // namespace gearrattle::core::internal

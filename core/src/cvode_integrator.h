// Internal: SUNDIALS CVODE behind an interface that names no SUNDIALS type. Every
// SUNDIALS call of the project is in cvode_integrator.cc, so that a move to SUNDIALS v7
// (SUNComm in sundials::Context, SUNContext_PushErrHandler instead of
// CVodeSetErrHandlerFn, sunrealtype everywhere) touches one file.
//
// The integrator advances a first-order system one internal step at a time between
// restarts (the event logic of cvode_propagator.cc restarts it at every region switch),
// with dense output over the last step and sign-change roots of the system's root
// functions.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gearrattle/solver_options.h"

namespace gearrattle::core::internal {

// The ODE y' = f(t, y), its root functions g(t, y) and its Jacobian, in plain arrays.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void RightHandSide(double t, const double* y, double* y_dot) const = 0;
  // Fills `count` root functions; false stops the integrator with a failure (used for a
  // non-finite t, where CVODE's root finder would otherwise loop).
  virtual bool RootFunctions(double t, const double* y, double* g, int count) const = 0;
  // d f / d y, column major (BDF's Newton iteration only).
  virtual void Jacobian(double t, const double* y, double* jacobian) const = 0;
  // The integrands of the quadratures q' = f_Q(t, y), only while the integrator has
  // quadratures in use (CvodeIntegrator::UseQuadratures).
  virtual void QuadratureRightHandSide(double /*t*/, const double* /*y*/,
                                       double* /*q_dot*/) const {}
};

// The error weights of CvodeIntegrator's test: 1 / (rtol |y_i| + atol_i), scaled by
// `tested_scale` = sqrt(n / tested) so that the weighted RMS norm over all n components
// equals the norm over the `tested` ones with their plain weights; the least positive
// double for a component with atol = +infinity (CVODE wants positive weights; that one
// leaves the norm). False when a tested weight is not positive and finite (y non-finite).
bool TestedErrorWeights(const double* y, const std::vector<double>& atol, double rtol,
                        double tested_scale, double* weights);

class CvodeIntegrator {
 public:
  enum class StepResult { kStep, kRoot, kStopTime, kFailure };

  // `absolute_tolerance` has one entry per component of the state. An entry of +infinity
  // takes its component out of CVODE's error test, and out of its corrector's convergence
  // test, which share the weights (TestedErrorWeights): it is integrated with the steps
  // the others choose, whose tests are then the ones they would have alone. Meant for
  // variational equations beside the linear state they linearise, whose corrector
  // iteration converges as the state's does (CVODES leaves forward sensitivities out of
  // its error test by default, CVodeSetSensErrCon, but keeps them in the convergence
  // test). Setting up fails unless every entry is positive and at least one finite.
  CvodeIntegrator(const OdeSystem* system, int state_size, const CvodeOptions& options,
                  const std::vector<double>& absolute_tolerance);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // False when setting up failed; failure() says why, and every call fails.
  bool ready() const;
  // Why the last call returned false (or kFailure).
  const std::string& failure() const;
  // Replaces the failure text (the propagator adds where it happened).
  void set_failure(std::string text);

  // The number of root functions in use; re-registered only when it changes.
  bool UseRootCount(int count);
  // Restarts at t from y, stopping at t_stop exactly.
  bool Restart(double t, double t_stop, const double* y);
  // One internal step towards t_stop: where it got and the state there.
  StepResult Step(double t_stop, double* t_reached, double* y);
  // After kRoot: per root function, +1 (rising), -1 (falling) or 0.
  bool RootDirections(int* directions);
  // The dense output of the last step at t.
  bool Interpolate(double t, double* y);
  // `count` quadratures integrated alongside the state (CVODE's quadrature feature: the
  // integrands are evaluated once per step, with the step's own method and step size, and
  // stay out of the error test), zero at every restart; 0 turns them off, so that a run
  // that wants none pays nothing.
  bool UseQuadratures(int count);
  // The quadratures at t inside the last step (their dense output): the integrals from
  // the last restart to t.
  bool QuadraturesAt(double t, double* q);

  // Internal steps and right-hand side calls since construction, over all restarts.
  bool Counters(std::int64_t* steps, std::int64_t* rhs_evaluations);

 private:
  struct Handles;
  std::unique_ptr<Handles> handles_;
};

}  // namespace gearrattle::core::internal

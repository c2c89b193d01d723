// Choice of solver and its numerical settings.
#pragma once

#include <cstdint>
#include <string>

#include "gearrattle/input_error.h"
#include "gearrattle/types.h"

namespace gearrattle::core {

// Counters default to -1 where a solver does not compute them.
struct SolverStatistics {
  std::int64_t segments = 0;         // closed-form pieces (exact) or root-separated arcs
  std::int64_t steps = -1;           // CVODE internal steps
  std::int64_t rhs_evaluations = -1; // CVODE right-hand side calls
  std::int64_t root_returns = -1;    // CVODE root returns
  // Exact solver: closed-form evaluations of the motion (ContactMotion::At and
  // FreeFlightMotion::At, each a few exponentials and sines) and root searches (a switch
  // or a turning point located to a few ulps in time). The cost budget of the unit tests
  // (cost_budget_test.cc) holds them; -1 for CVODE.
  std::int64_t evaluations = -1;
  std::int64_t root_searches = -1;
  // Exact solver: samples in contact taken by the phasors' rotation from the sample before
  // (ContactSampleWalk), a few multiplications each, not counted in evaluations; -1 for
  // CVODE.
  std::int64_t walked_samples = -1;
};

struct CvodeOptions {
  CvodeMethod method = CvodeMethod::kAdams;  // the problem is not stiff between switches
  double relative_tolerance = 1e-10;
  // Absolute tolerance on x; the one on v is this times w_n, so both are scaled alike.
  double absolute_tolerance_m = 1e-15;
  long max_steps_per_period = 1000000;
};

struct SolverOptions {
  SolverKind kind = SolverKind::kExact;
  CvodeOptions cvode;  // used when kind == kCvode

  // Returns false and explains in *error (field, value, allowed range) if invalid.
  bool IsValid(std::string* error) const;
  // Records every violation (field names "model.solver.*").
  void CheckInto(ViolationCollector* violations) const;
};

struct Model;
// Throws InvalidInputError when the solver cannot run the model: the exact solver needs
// closed forms, which the smooth (Fourier) mesh stiffness has not.
void RequireSolverSupports(const Model& model, const SolverOptions& solver);

}  // namespace gearrattle::core

#include "gearrattle/solver_options.h"

namespace gearrattle::core {

void SolverOptions::CheckInto(ViolationCollector* v) const {
  if (kind != SolverKind::kExact && kind != SolverKind::kCvode) {
    v->Add("solver.kind", std::to_string(static_cast<int>(kind)), "exact or cvode");
  }
  if (kind != SolverKind::kCvode) return;
  if (cvode.method != CvodeMethod::kAdams && cvode.method != CvodeMethod::kBdf) {
    v->Add("solver.cvode.method", std::to_string(static_cast<int>(cvode.method)),
           "adams or bdf");
  }
  // Tighter than 1e-14 is below what double precision can deliver over a period.
  v->RequireInRange("solver.cvode.relative_tolerance", cvode.relative_tolerance, 1e-14, 1e-2,
                    true);
  v->RequireInRange("solver.cvode.absolute_tolerance_m", cvode.absolute_tolerance_m, 1e-20,
                    1e-6, true);
  v->RequireIntInRange("solver.cvode.max_steps_per_period", cvode.max_steps_per_period, 10,
                       1000000000LL);
}

bool SolverOptions::IsValid(std::string* error) const {
  ViolationCollector v;
  CheckInto(&v);
  if (!v.empty() && error != nullptr) *error = InvalidInputError(v.violations()).what();
  return v.empty();
}

}  // namespace gearrattle::core

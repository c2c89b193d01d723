#include "gearrattle/solver_options.h"

#include "gearrattle/model.h"

namespace gearrattle::core {

void RequireSolverSupports(const Model& model, const SolverOptions& solver) {
  if (solver.kind == SolverKind::kExact && model.mesh && model.mesh->fourier_terms != 0) {
    ViolationCollector v;
    v.Add("model.gear_pair.mesh_cycle.fourier_terms", std::to_string(model.mesh->fourier_terms),
          "0 with the exact solver (a smooth stiffness has no closed form; use the CVODE "
          "solver)");
    v.ThrowIfAny();
  }
}

void SolverOptions::CheckInto(ViolationCollector* v) const {
  if (kind != SolverKind::kExact && kind != SolverKind::kCvode) {
    v->Add("model.solver.kind", std::to_string(static_cast<int>(kind)), "exact or cvode");
  }
  if (kind != SolverKind::kCvode) return;
  if (cvode.method != CvodeMethod::kAdams && cvode.method != CvodeMethod::kBdf) {
    v->Add("model.solver.cvode_method", std::to_string(static_cast<int>(cvode.method)),
           "adams or bdf");
  }
  // Tighter than 1e-14 is below what double precision can deliver over a period.
  v->RequireInRange("model.solver.relative_tolerance", cvode.relative_tolerance, 1e-14, 1e-2,
                    true);
  v->RequireInRange("model.solver.absolute_tolerance_m", cvode.absolute_tolerance_m, 1e-20,
                    1e-6, true);
  // Not an input of the API (its default always holds there): reported against the
  // solver message as a whole.
  if (cvode.max_steps_per_period < 10 || cvode.max_steps_per_period > 1000000000L) {
    v->AddDerived("model.solver", "max_steps_per_period",
                  std::to_string(cvode.max_steps_per_period), "an integer in [10, 1000000000]");
  }
}

bool SolverOptions::IsValid(std::string* error) const {
  ViolationCollector v;
  CheckInto(&v);
  if (!v.empty() && error != nullptr) *error = InvalidInputError(v.violations()).what();
  return v.empty();
}

}  // namespace gearrattle::core

#include "system_strobe.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "gearrattle/system_steady_state.h"

namespace gearrattle::core::internal {

double SystemStrobeTolerance(const SystemModel& system, const SolverOptions& solver,
                             double tolerance) {
  if (tolerance != 0.0) return tolerance;
  return SystemLengthScale(system) * (solver.kind == SolverKind::kExact
                                          ? kSystemExactRelativeTolerance
                                          : kSystemCvodeRelativeTolerance);
}

double FastestNaturalRate(const SystemDynamics& d) {
  Eigen::MatrixXd k = d.stiffness();
  for (const SystemElement& e : d.elements()) k += e.stiffness * e.direction * e.direction.transpose();
  const Eigen::LLT<Eigen::MatrixXd> m(d.mass());
  const Eigen::MatrixXd l_inverse = m.matrixL().solve(Eigen::MatrixXd::Identity(d.size(), d.size()));
  const Eigen::MatrixXd symmetric = l_inverse * k * l_inverse.transpose();
  const double largest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(symmetric, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  return largest > 0.0 ? std::sqrt(largest) : d.omega();
}

StrobeTest<Eigen::VectorXd> SystemStrobeTest(double tolerance, double rate, int n) {
  using Vector = Eigen::VectorXd;
  StrobeTest<Vector> test;
  test.within = [tolerance, rate, n](const Vector& a, const Vector& b) {
    const Vector d = (a - b).cwiseAbs();
    return d.head(n).maxCoeff() < tolerance && d.tail(n).maxCoeff() < tolerance * rate;
  };
  test.distance = [rate, n](const Vector& a, const Vector& b) {
    const Vector d = (a - b).cwiseAbs();
    return std::max(d.head(n).maxCoeff(), d.tail(n).maxCoeff() / rate);
  };
  test.min_spread = tolerance;
  return test;
}

void CheckSystemStart(ViolationCollector* v, const SolverOptions& solver,
                      const std::vector<double>& initial_q, const std::vector<double>& initial_v,
                      int coordinates) {
  ViolationCollector solver_violations;
  solver.CheckInto(&solver_violations);
  for (FieldViolation violation : solver_violations.violations()) {
    const std::string prefix = "model.";
    if (violation.field.rfind(prefix, 0) == 0) {
      violation.field = "system." + violation.field.substr(prefix.size());
    }
    v->Append({violation});
  }
  for (const auto& [field, x] : {std::pair{"system.initial_state.q", &initial_q},
                                 std::pair{"system.initial_state.v", &initial_v}}) {
    if (!x->empty() && static_cast<int>(x->size()) != coordinates) {
      v->Add(field, std::to_string(x->size()) + " entries",
             std::to_string(coordinates) + " entries, one per coordinate");
      continue;
    }
    for (std::size_t i = 0; i < x->size(); ++i) {
      v->RequireFinite(std::string(field) + "[" + std::to_string(i) + "]", (*x)[i]);
    }
  }
}

Eigen::VectorXd SystemEntries(const std::vector<double>& x, int n) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < static_cast<int>(x.size()); ++i) v(i) = x[static_cast<std::size_t>(i)];
  return v;
}

}  // namespace gearrattle::core::internal

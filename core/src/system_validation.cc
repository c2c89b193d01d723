// ValidateSystem (gearrattle/system.h): every rule checked, every violation named by the
// API's path of the field, all reported at once.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "gearrattle/system.h"
#include "system_dynamics.h"

namespace gearrattle::core {
namespace {

std::string Index(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

// A vector of n finite numbers (empty allowed when `optional`).
bool CheckVector(ViolationCollector* v, const std::string& field, const std::vector<double>& x,
                 int n, bool optional) {
  if (x.empty() && optional) return true;
  if (static_cast<int>(x.size()) != n) {
    v->Add(field, std::to_string(x.size()) + " entries",
           std::to_string(n) + " entries, one per coordinate");
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < x.size(); ++i) ok = v->RequireFinite(Index(field, i), x[i]) && ok;
  return ok;
}

// Entry (i, j) of a matrix by its API path: the matrix is a list of rows, each a message
// with its numbers in `values` ("system.mass[1].values[0]").
std::string Entry(const std::string& matrix, std::size_t i, std::size_t j) {
  return Index(Index(matrix, i) + ".values", j);
}

// An n x n matrix of finite numbers (empty allowed when `optional`), symmetric to 1e-12 of
// its largest entry; its smallest eigenvalue must exceed `-tolerance` (semidefinite) or be
// positive (`definite`).
bool CheckMatrix(ViolationCollector* v, const std::string& field,
                 const SystemModel::Matrix& a, int n, bool optional, bool definite) {
  if (a.empty() && optional) return true;
  if (static_cast<int>(a.size()) != n) {
    v->Add(field, std::to_string(a.size()) + " rows", std::to_string(n) + " rows of " +
                                                         std::to_string(n) + " numbers");
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (static_cast<int>(a[i].size()) != n) {
      v->Add(Index(field, i) + ".values", std::to_string(a[i].size()) + " entries",
             std::to_string(n) + " entries");
      ok = false;
      continue;
    }
    for (std::size_t j = 0; j < a[i].size(); ++j) {
      ok = v->RequireFinite(Entry(field, i, j), a[i][j]) && ok;
    }
  }
  if (!ok) return false;
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) m(i, j) = a[i][j];
  }
  const double scale = m.cwiseAbs().maxCoeff();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (std::abs(m(i, j) - m(j, i)) > 1e-12 * scale) {
        v->Add(Entry(field, i, j), FormatDouble(m(i, j)),
               "equal to " + Entry(field, j, i) + " = " + FormatDouble(m(j, i)) +
                   " (the matrix is symmetric)");
        return false;
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m, Eigen::EigenvaluesOnly);
  const double smallest = eigen.eigenvalues().minCoeff();
  // Rounding of an eigensolver: a few ulps of the largest eigenvalue.
  const double rounding = 1e-12 * std::max(scale, eigen.eigenvalues().cwiseAbs().maxCoeff());
  if (definite ? !(smallest > rounding) : smallest < -rounding) {
    v->AddDerived(field, "smallest eigenvalue", FormatDouble(smallest),
                  definite ? "> 0 (positive definite)" : ">= 0 (positive semidefinite)");
    return false;
  }
  return true;
}

void CheckClearances(ViolationCollector* v, const SystemModel& s, int n) {
  std::set<std::string> names;
  for (std::size_t e = 0; e < s.clearances.size(); ++e) {
    const ClearanceSpec& c = s.clearances[e];
    const std::string field = Index("system.clearances", e);
    if (!names.insert(c.name).second) {
      v->Add(field + ".name", c.name.empty() ? "\"\"" : c.name, "a name no other clearance has");
    }
    if (CheckVector(v, field + ".direction", c.direction, n, false) &&
        std::all_of(c.direction.begin(), c.direction.end(), [](double x) { return x == 0.0; })) {
      v->Add(field + ".direction", "all zero", "a direction with a non-zero entry");
    }
    if (!c.upper && !c.lower) {
      v->Add(field + ".upper", "none", "an upper stop, a lower stop or both");
    }
    if (c.upper) v->RequireFinite(field + ".upper", *c.upper);
    if (c.lower) v->RequireFinite(field + ".lower", *c.lower);
    if (c.upper && c.lower && std::isfinite(*c.upper) && std::isfinite(*c.lower) &&
        !(*c.lower < *c.upper)) {
      v->Add(field + ".lower", FormatDouble(*c.lower),
             "< upper = " + FormatDouble(*c.upper));
    }
    v->RequirePositive(field + ".stiffness", c.stiffness);
    v->RequireNonNegative(field + ".damping", c.damping);
  }
}

void CheckForcing(ViolationCollector* v, const SystemForcing& f, int n,
                  const SystemLimits& limits) {
  // Periods of 1e-12 to 1e12 time units: the period, its multiples and the phases of the
  // forcing stay finite and well scaled (a subnormal frequency had an infinite period).
  v->RequireInRange("system.forcing.frequency_hz", f.frequency_hz, 1e-12, 1e12, true);
  CheckVector(v, "system.forcing.mean", f.mean, n, true);
  v->RequireIntInRange("system.forcing.harmonics", static_cast<long long>(f.harmonics.size()), 0,
                       limits.max_harmonics);
  std::set<int> orders;
  for (std::size_t j = 0; j < f.harmonics.size(); ++j) {
    const SystemHarmonic& h = f.harmonics[j];
    const std::string field = Index("system.forcing.harmonics", j);
    if (v->RequireIntInRange(field + ".order", h.order, 1, limits.max_order) &&
        !orders.insert(h.order).second) {
      v->Add(field + ".order", std::to_string(h.order), "an order no other harmonic has");
    }
    CheckVector(v, field + ".amplitude", h.amplitude, n, false);
    CheckVector(v, field + ".phase_rad", h.phase_rad, n, true);
  }
}

}  // namespace

double SystemModel::Omega() const { return 2.0 * std::numbers::pi * forcing.frequency_hz; }
double SystemModel::Period() const { return 1.0 / forcing.frequency_hz; }

void ValidateSystem(const SystemModel& s, const SystemLimits& limits) {
  ViolationCollector v;
  const int n = s.size();
  if (!v.RequireIntInRange("system.coordinates", n, 1, limits.max_coordinates)) v.ThrowIfAny();
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.coordinates.size(); ++i) {
    if (!names.insert(s.coordinates[i]).second) {
      v.Add(Index("system.coordinates", i), s.coordinates[i], "a name no other coordinate has");
    }
  }
  CheckMatrix(&v, "system.mass", s.mass, n, false, /*definite=*/true);
  CheckMatrix(&v, "system.stiffness", s.stiffness, n, true, false);
  CheckMatrix(&v, "system.damping", s.damping, n, true, false);
  v.RequireIntInRange("system.clearances", static_cast<long long>(s.clearances.size()), 0,
                      limits.max_clearances);
  CheckClearances(&v, s, n);
  CheckForcing(&v, s.forcing, n, limits);
  v.ThrowIfAny();
  // Only now is the model whole enough to ask which directions nothing restrains.
  if (std::optional<std::string> drift = internal::UnrestrainedDriftDirection(s)) {
    v.Add("system.forcing.mean", *drift,
          "zero along every direction that no stiffness, damping or clearance reaches (such "
          "a direction drifts without bound)");
  }
  v.ThrowIfAny();
}

}  // namespace gearrattle::core

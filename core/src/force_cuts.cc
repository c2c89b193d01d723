#include "force_cuts.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bracketed_root.h"

namespace gearrattle::core::internal {
namespace {

// Cells per period per unit of the highest order: a few per half-wave of the fastest
// harmonic, so that most cells are settled by the bounds without halving.
constexpr int kCellsPerOrder = 32;
// Halvings of a cell before a sign change is taken as found where it is (a double or
// triple root of a derivative: a tangency, whose exact place no cut depends on).
constexpr int kMaxDepth = 48;

// Bound on |d^n F / dt^n| over all t (n >= 1): the sum of the harmonics' amplitudes.
double DerivativeBound(const Model& m, int n) {
  double bound = m.force_amplitude_n * std::pow(m.omega_rad_s, n);
  for (const ForceHarmonic& h : m.harmonics) {
    bound += std::abs(h.amplitude_n) * std::pow(h.order * m.BaseFrequency(), n);
  }
  return bound;
}

class SignChangeFinder {
 public:
  SignChangeFinder(const Model& model, int n, std::vector<double>* out)
      : model_(model), n_(n), curvature_(DerivativeBound(model, n + 2)),
        next_curvature_(DerivativeBound(model, n + 3)), out_(out) {}

  void Cell(double l, double r, double fl, double fr, int depth) {
    const double h = r - l;
    const bool same_sign = (fl < 0.0) == (fr < 0.0);
    // f stays above its chord minus h^2/8 max|f''|: no zero when both ends exceed that.
    if (same_sign && std::min(std::abs(fl), std::abs(fr)) > 0.125 * h * h * curvature_) return;
    if (!same_sign && Monotone(l, r, h)) {
      out_->push_back(Root(l, r, fl, fr));
      return;
    }
    if (depth >= kMaxDepth) {
      if (!same_sign) out_->push_back(Root(l, r, fl, fr));
      return;
    }
    const double mid = l + 0.5 * h;
    const double fm = Value(mid);
    Cell(l, mid, fl, fm, depth + 1);
    Cell(mid, r, fm, fr, depth + 1);
  }

  double Value(double tau) const { return ForceDerivative(model_, n_, tau); }

 private:
  // f' keeps its sign on [l, r] (the same chord bound one derivative up).
  bool Monotone(double l, double r, double h) const {
    const double gl = ForceDerivative(model_, n_ + 1, l);
    const double gr = ForceDerivative(model_, n_ + 1, r);
    return (gl < 0.0) == (gr < 0.0) &&
           std::min(std::abs(gl), std::abs(gr)) > 0.125 * h * h * next_curvature_;
  }

  double Root(double l, double r, double fl, double fr) const {
    return FindSignChange([this](double t) { return Value(t); }, l, r, fl, fr, TimeTolerance(r));
  }

  const Model& model_;
  const int n_;
  const double curvature_;
  const double next_curvature_;
  std::vector<double>* out_;
};

}  // namespace

double ForceDerivative(const Model& m, int n, double tau) {
  const double quarter_turns = 0.5 * std::numbers::pi * n;
  double value = (n == 0 ? m.mean_force_n : 0.0) +
                 m.force_amplitude_n * std::pow(m.omega_rad_s, n) *
                     std::sin(m.omega_rad_s * tau + m.phase_rad + quarter_turns);
  for (const ForceHarmonic& h : m.harmonics) {
    const double w = h.order * m.BaseFrequency();
    value += h.amplitude_n * std::pow(w, n) * std::sin(w * tau + h.phase_rad + quarter_turns);
  }
  return value;
}

std::vector<double> ForceSignChanges(const Model& model) {
  const double period = model.Period();
  const int cells = kCellsPerOrder * model.HighestOrder();
  std::vector<double> cuts;
  for (int n = 0; n <= 2; ++n) {
    SignChangeFinder finder(model, n, &cuts);
    double left = 0.0;
    double f_left = finder.Value(left);
    for (int i = 1; i <= cells; ++i) {
      const double right = period * i / cells;
      const double f_right = finder.Value(right);
      finder.Cell(left, right, f_left, f_right, 0);
      left = right;
      f_left = f_right;
    }
  }
  for (double& cut : cuts) {
    if (cut >= period) cut -= period;  // the period's end is the next one's start
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  return cuts;
}

}  // namespace gearrattle::core::internal

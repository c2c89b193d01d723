#include "system_orbit_observer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "gearrattle/floquet.h"

namespace gearrattle::core::internal {

void ScaledMatrix::PreMultiply(const Eigen::MatrixXd& left) {
  m = left * m;
  const double size = m.cwiseAbs().maxCoeff();
  if (!(size > 0.0) || !std::isfinite(size)) return;
  m /= size;
  log_scale += std::log(size);
}

namespace {

// D A D^-1 with D diagonal, its entries powers of two (so that the similarity is exact),
// chosen so that each row and its column have about the same norm (the balancing of
// Parlett and Reinsch, as LAPACK's gebal does it). A monodromy in (q, q') couples lengths
// with rates: dq'/dq and dq/dq' differ by the square of the fastest rate (1e9 for the
// idler train), and an eigensolver on the raw matrix loses that many digits in the
// multipliers (measured: 3e-8 between runs whose switch times differed by 30 ulps).
Eigen::MatrixXd Balanced(Eigen::MatrixXd a) {
  const Eigen::Index n = a.rows();
  for (int sweep = 0; sweep < 64; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double row = a.row(i).cwiseAbs().sum() - std::abs(a(i, i));
      const double column = a.col(i).cwiseAbs().sum() - std::abs(a(i, i));
      if (!(row > 0.0) || !(column > 0.0) || !std::isfinite(row + column)) continue;
      // The power of two f that brings column * f and row / f within a factor 2.
      double f = 1.0, c = column;
      while (c < row / 2.0) {
        f *= 2.0;
        c *= 4.0;
      }
      while (c >= row * 2.0) {
        f /= 2.0;
        c /= 4.0;
      }
      if ((c + row) / f < 0.95 * (column + row)) {
        a.row(i) /= f;
        a.col(i) *= f;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return a;
}

}  // namespace

SystemFloquet AnalyzeSystemMonodromy(const ScaledMatrix& monodromy, bool grazing) {
  SystemFloquet floquet;
  floquet.computed = true;
  floquet.grazing = grazing;
  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(Balanced(monodromy.m),
                                                  /*computeEigenvectors=*/false);
  const Eigen::VectorXcd& values = eigen.eigenvalues();
  const double scale = std::exp(monodromy.log_scale);
  for (int i = 0; i < values.size(); ++i) {
    SystemMultiplier mu;
    mu.re = values(i).real() * scale;
    mu.im = values(i).imag() * scale;
    mu.log_modulus = std::log(std::abs(values(i))) + monodromy.log_scale;
    floquet.multipliers.push_back(mu);
  }
  std::sort(floquet.multipliers.begin(), floquet.multipliers.end(),
            [](const SystemMultiplier& a, const SystemMultiplier& b) {
              if (a.log_modulus != b.log_modulus) return a.log_modulus > b.log_modulus;
              return a.im > b.im;  // a complex pair: +im first
            });
  floquet.stable = true;
  for (const SystemMultiplier& mu : floquet.multipliers) {
    floquet.log_determinant += mu.log_modulus;
    floquet.stable = floquet.stable && mu.log_modulus < 0.0;
  }
  return floquet;
}

SystemOrbitObserver::SystemOrbitObserver(const SystemDynamics& dynamics, double duration,
                                         double length_scale, bool rate_extrema)
    : dynamics_(dynamics), duration_(duration), n_(dynamics.size()),
      elements_(static_cast<int>(dynamics.elements().size())), rate_extrema_(rate_extrema),
      square_integral_(Eigen::VectorXd::Zero(n_)),
      velocity_square_integral_(Eigen::VectorXd::Zero(n_)),
      fourier_integral_(Eigen::MatrixXcd::Zero(n_, 9)),
      element_dissipated_(elements_, 0.0), time_upper_(elements_, 0.0),
      time_lower_(elements_, 0.0), impact_v2_(elements_, 0.0), impact_vmax_(elements_, 0.0),
      entries_upper_(elements_, 0), entries_lower_(elements_, 0),
      grazing_margin_(length_scale), monodromy_(2 * n_) {}

void SystemOrbitObserver::Consider(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (!have_extremes_) {
    max_ = min_ = q;
    if (rate_extrema_) rate_max_ = rate_min_ = v;
    have_extremes_ = true;
    return;
  }
  max_ = max_.cwiseMax(q);
  min_ = min_.cwiseMin(q);
  if (!rate_extrema_) return;
  rate_max_ = rate_max_.cwiseMax(v);
  rate_min_ = rate_min_.cwiseMin(v);
}

void SystemOrbitObserver::Start(const Eigen::VectorXd& q, const Eigen::VectorXd& v) { Consider(q, v); }

void SystemOrbitObserver::OnArc(RegionKey region, double t_begin, double t_end,
                                const Eigen::VectorXd& q_end, const Eigen::VectorXd& v_end) {
  Consider(q_end, v_end);
  for (int e = 0; e < elements_; ++e) {
    const ElementState state = StateOf(region, e);
    if (state == ElementState::kUpper) time_upper_[e] += t_end - t_begin;
    if (state == ElementState::kLower) time_lower_[e] += t_end - t_begin;
  }
}

void SystemOrbitObserver::OnSwitch(double /*t*/, int element, ElementState before,
                                   ElementState after, double gap_rate) {
  if (before != ElementState::kFree) return;  // leaving contact is no impact
  (after == ElementState::kUpper ? entries_upper_ : entries_lower_)[element] += 1;
  impact_v2_[element] += gap_rate * gap_rate;
  impact_vmax_[element] = std::max(impact_vmax_[element], std::abs(gap_rate));
}

void SystemOrbitObserver::OnTurningPoint(double /*t*/, int index, double value,
                                         bool /*is_maximum*/) {
  if (index < n_) {
    if (have_extremes_) {
      max_(index) = std::max(max_(index), value);
      min_(index) = std::min(min_(index), value);
    }
    return;
  }
  // A gap's turning point: how close it comes to changing the element's state.
  const SystemElement& el = dynamics_.elements()[index - n_];
  double distance = std::numeric_limits<double>::infinity();
  if (el.has_upper()) distance = std::min(distance, std::abs(value - el.upper));
  if (el.has_lower()) distance = std::min(distance, std::abs(value - el.lower));
  grazing_margin_ = std::min(grazing_margin_, distance);
}

void SystemOrbitObserver::OnRateTurningPoint(double /*t*/, int coordinate, double rate) {
  if (!have_extremes_ || !rate_extrema_) return;
  rate_max_(coordinate) = std::max(rate_max_(coordinate), rate);
  rate_min_(coordinate) = std::min(rate_min_(coordinate), rate);
}

void SystemOrbitObserver::OnQuadratureNode(RegionKey region, double tau, double weight,
                                           const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  square_integral_ += weight * q.cwiseAbs2();
  velocity_square_integral_ += weight * v.cwiseAbs2();
  const double w = dynamics_.omega();
  for (int k = 0; k < 9; ++k) {
    fourier_integral_.col(k) += (weight * std::polar(1.0, -k * w * tau)) * q.cast<Complexd>();
  }
  input_work_ += weight * v.dot(dynamics_.Force(tau));
  dissipated_ += weight * v.dot(dynamics_.damping() * v);
  for (int e = 0; e < elements_; ++e) {
    if (StateOf(region, e) == ElementState::kFree) continue;
    const SystemElement& el = dynamics_.elements()[e];
    const double rate = el.direction.dot(v);
    const double loss = weight * el.damping * rate * rate;
    element_dissipated_[e] += loss;
    dissipated_ += loss;
  }
}

void SystemOrbitObserver::Finish(SystemSteadyResult* result) const {
  result->duration_s = duration_;
  result->coordinates.clear();
  for (int i = 0; i < n_; ++i) {
    CoordinateMetrics c;
    c.name = dynamics_.coordinates()[i];
    if (have_extremes_) {
      c.max = max_(i);
      c.min = min_(i);
      if (rate_extrema_) {
        c.velocity_max = rate_max_(i);
        c.velocity_min = rate_min_(i);
      }
    }
    c.rms = std::sqrt(square_integral_(i) / duration_);
    c.velocity_rms = std::sqrt(velocity_square_integral_(i) / duration_);
    // The amplitudes as they always were (|2 I| / D, not |Q_k|, which may differ in the
    // last bit): pinned references hold them to the bit.
    const double share = 1.0 / duration_;
    c.fourier_amplitudes[0] = std::abs(fourier_integral_(i, 0)) / duration_;
    c.fourier_coefficients[0] = share * fourier_integral_(i, 0);
    for (int k = 1; k < 9; ++k) {
      c.fourier_amplitudes[k] = 2.0 * std::abs(fourier_integral_(i, k)) / duration_;
      c.fourier_coefficients[k] = (2.0 * share) * fourier_integral_(i, k);
    }
    result->coordinates.push_back(c);
  }
  result->clearances.clear();
  for (int e = 0; e < elements_; ++e) {
    ClearanceMetrics c;
    c.name = dynamics_.elements()[e].name;
    c.entries_upper = entries_upper_[e];
    c.entries_lower = entries_lower_[e];
    c.contact_fraction_upper = time_upper_[e] / duration_;
    c.contact_fraction_lower = time_lower_[e] / duration_;
    const int entries = c.entries_upper + c.entries_lower;
    c.impact_rate_hz = entries / duration_;
    if (entries > 0) c.impact_velocity_rms = std::sqrt(impact_v2_[e] / entries);
    c.impact_velocity_max = impact_vmax_[e];
    c.dissipated_power_w = element_dissipated_[e] / duration_;
    result->clearances.push_back(c);
  }
  result->input_power_w = input_work_ / duration_;
  result->dissipated_power_w = dissipated_ / duration_;
  result->grazing_margin = grazing_margin_;
}

RunOutcome DescribeSystemOrbit(SystemPropagator* propagator, double length_scale, int k,
                               SystemPhaseState* phase, bool floquet,
                               const CancellationToken* cancel, SystemSteadyResult* result,
                               std::vector<std::vector<double>>* strobes, bool rate_extrema) {
  const SystemDynamics& dynamics = propagator->dynamics();
  const double period = dynamics.period();
  SystemOrbitObserver orbit(dynamics, k * period, length_scale, rate_extrema);
  orbit.Start(phase->q, phase->v);
  for (int p = 0; p < k; ++p) {
    const RunOutcome outcome = propagator->Advance(p, 0.0, period, phase, &orbit, cancel);
    if (outcome != RunOutcome::kCompleted) return outcome;
    if (strobes != nullptr) {
      std::vector<double> state(phase->q.data(), phase->q.data() + phase->q.size());
      state.insert(state.end(), phase->v.data(), phase->v.data() + phase->v.size());
      strobes->push_back(std::move(state));
    }
  }
  orbit.Finish(result);
  if (floquet) {
    result->floquet = AnalyzeSystemMonodromy(
        orbit.monodromy(), orbit.grazing_margin() < kGrazingTolerance * length_scale);
  }
  return RunOutcome::kCompleted;
}

}  // namespace gearrattle::core::internal

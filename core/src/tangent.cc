#include "tangent.h"

#include <cmath>
#include <utility>

#include "phi_functions.h"

namespace gearrattle::core::internal {

ScaledMatrix2 ContactTransition(const ContactConstants& contact, double s) {
  const double wd = contact.damped_frequency;
  const double c = std::cos(wd * s);
  const double sn = std::sin(wd * s);
  const double ratio = contact.sigma / wd;
  ScaledMatrix2 out{{c + ratio * sn, sn / wd, -(contact.natural_frequency_sq / wd) * sn,
                     c - ratio * sn},
                    -contact.sigma * s};
  out.Normalize();
  return out;
}

ScaledMatrix2 FreeFlightTransition(double decay_rate, double s) {
  if (decay_rate == 0.0) return {{1.0, s, 0.0, 1.0}, 0.0};
  const PhiAndExponential<double> phi = EvaluatePhiAndExponential(decay_rate * s);
  ScaledMatrix2 out{{1.0, s * phi.phi1, 0.0, phi.exponential}, 0.0};
  out.Normalize();
  return out;
}

Matrix2 DampingSaltation(double damping_before, double damping_after, double mass) {
  return {1.0, 0.0, -(damping_after - damping_before) / mass, 1.0};
}

FloquetAnalysis AnalyzeMonodromy(const ScaledMatrix2& monodromy, bool grazing) {
  FloquetAnalysis out;
  out.computed = true;
  out.grazing = grazing;
  const Matrix2& m = monodromy.m;
  const double scale = std::exp(monodromy.log_scale);
  out.monodromy = {m.a11, m.a12, m.a21, m.a22};
  out.monodromy_log_scale = monodromy.log_scale;
  const double half_trace = 0.5 * m.Trace();
  const double det = m.Determinant();
  const double discriminant = half_trace * half_trace - det;
  auto log_abs = [&](double value) { return std::log(std::abs(value)) + monodromy.log_scale; };
  if (discriminant >= 0.0) {
    // The root of larger modulus without cancellation, the other from the product.
    const double r1 = half_trace + std::copysign(std::sqrt(discriminant), half_trace);
    const double r2 = r1 != 0.0 ? det / r1 : 0.0;
    out.multipliers[0] = {r1 * scale, 0.0, log_abs(r1)};
    out.multipliers[1] = {r2 * scale, 0.0, log_abs(r2)};
    if (std::abs(r2) > std::abs(r1)) std::swap(out.multipliers[0], out.multipliers[1]);
  } else {
    const double im = std::sqrt(-discriminant);
    const double log_modulus = 0.5 * std::log(det) + monodromy.log_scale;
    out.multipliers[0] = {half_trace * scale, im * scale, log_modulus};
    out.multipliers[1] = {half_trace * scale, -im * scale, log_modulus};
  }
  out.log_determinant = out.multipliers[0].log_modulus + out.multipliers[1].log_modulus;
  out.stable = out.multipliers[0].log_modulus < 0.0;
  return out;
}

}  // namespace gearrattle::core::internal

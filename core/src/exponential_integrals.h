// Internal: closed-form integrals over an arc [0, S] of products of terms Re[c e^(z s)]
// with complex coefficient c and rate z. On an arc of the piecewise-linear flow every
// velocity, force and gap is a sum of such terms (a decaying oscillation, harmonics of the
// forcing, constants), so the power integrals int F x' and int c x'^2 are sums of
//
//   int_0^S Re[a e^(z s)] Re[b e^(y s)] ds = 1/2 Re[a b E(z + y) + a conj(b) E(z + conj(y))],
//   E(z) = int_0^S e^(z s) ds = S phi_1(z S),
//
// with phi_1 summed by its series near 0 (phi_functions.h), so that neither a short arc
// nor a rate sum near zero (a harmonic times itself, the transient times its own
// conjugate, 2 sigma S small) cancels.
#pragma once

#include <complex>

#include "phi_functions.h"

namespace gearrattle::core::internal {

// The two integrals of an arc's power balance: int F x' ds (the forcing's work) and
// int x'^2 ds (the damping's work is c times it).
struct ArcPowerIntegrals {
  double force_velocity = 0.0;
  double velocity_squared = 0.0;
};

// Re[coefficient e^(rate s)].
struct ExponentialTerm {
  std::complex<double> coefficient;
  std::complex<double> rate;
};

// int_0^S e^(z s) ds; S exactly for z = 0.
inline std::complex<double> IntegralOfExponential(std::complex<double> z, double span) {
  const std::complex<double> zs = z * span;
  if (std::abs(zs) < phi_detail::kSeriesRadius) return span * phi_detail::Series(zs, 1);
  return (std::exp(zs) - 1.0) / z;
}

// int_0^S Re[a e^(z s)] Re[b e^(y s)] ds.
inline double IntegralOfProduct(const ExponentialTerm& a, const ExponentialTerm& b, double span) {
  const std::complex<double> same = a.coefficient * b.coefficient *
                                    IntegralOfExponential(a.rate + b.rate, span);
  const std::complex<double> crossed = a.coefficient * std::conj(b.coefficient) *
                                       IntegralOfExponential(a.rate + std::conj(b.rate), span);
  return 0.5 * (same.real() + crossed.real());
}

// int_0^S (sum_i Re[t_i e^(z_i s)])^2 ds over `count` terms: the pairs once each.
inline double IntegralOfSquare(const ExponentialTerm* terms, int count, double span) {
  double sum = 0.0;
  for (int i = 0; i < count; ++i) {
    sum += IntegralOfProduct(terms[i], terms[i], span);
    for (int j = i + 1; j < count; ++j) sum += 2.0 * IntegralOfProduct(terms[i], terms[j], span);
  }
  return sum;
}

}  // namespace gearrattle::core::internal

// The "phi functions" of exponential integrators,
//
//   phi_1(z) = (e^z - 1) / z,   phi_2(z) = (e^z - 1 - z) / z^2,
//   phi_3(z) = (e^z - 1 - z - z^2/2) / z^3,
//
// evaluated without cancellation: by their Taylor series sum_k z^k / (k + n)! near 0,
// by the recurrence phi_(n+1) = (phi_n - 1/n!) / z away from it. They let the
// free-flight closed forms be written as increments that vanish at the start of a
// segment, so that nothing of size F_p / (m w^2) (about 0.6 m at 20 Hz) is ever added to
// reach an answer of 1e-4 m.
#pragma once

#include <array>
#include <cmath>
#include <complex>

namespace gearrattle::core::internal {


template <typename T>
struct Phi123 {
  T phi1, phi2, phi3;
};

namespace phi_detail {
// Below this |z| the series is used; 30 terms reach 2^30 / 30! ~ 4e-24, and the
// recurrence loses at most two bits at |z| = 2.
inline constexpr double kSeriesRadius = 2.0;
inline constexpr int kSeriesTerms = 30;

constexpr std::array<double, kSeriesTerms + 4> InverseFactorials() {
  std::array<double, kSeriesTerms + 4> table{};
  double value = 1.0;
  for (int k = 0; k < kSeriesTerms + 4; ++k) {
    if (k > 0) value /= k;
    table[k] = value;
  }
  return table;
}
inline constexpr auto kInverseFactorial = InverseFactorials();

template <typename T>
T Series(T z, int n) {
  T sum = T(kInverseFactorial[kSeriesTerms + n]);
  for (int k = kSeriesTerms - 1; k >= 0; --k) sum = sum * z + T(kInverseFactorial[k + n]);
  return sum;
}

inline double ExpMinusOne(double z) { return std::expm1(z); }
inline std::complex<double> ExpMinusOne(std::complex<double> z) {
  // expm1 of a complex argument, accurate for |z| >= kSeriesRadius where it is used.
  return std::exp(z) - 1.0;
}
}  // namespace phi_detail

template <typename T>
Phi123<T> EvaluatePhi(T z) {
  using std::abs;
  if (abs(z) < phi_detail::kSeriesRadius) {
    return {phi_detail::Series(z, 1), phi_detail::Series(z, 2), phi_detail::Series(z, 3)};
  }
  const T phi1 = phi_detail::ExpMinusOne(z) / z;
  const T phi2 = (phi1 - T(1.0)) / z;
  const T phi3 = (phi2 - T(0.5)) / z;
  return {phi1, phi2, phi3};
}

}  // namespace gearrattle::core::internal

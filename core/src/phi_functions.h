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

// 1/k! for k < kSeriesTerms + 8 (the phi_3-only sums below reach k = 36).
constexpr std::array<double, kSeriesTerms + 8> InverseFactorials() {
  std::array<double, kSeriesTerms + 8> table{};
  double value = 1.0;
  for (int k = 0; k < kSeriesTerms + 8; ++k) {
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

// phi_1..3 together with e^z itself: what one free-flight evaluation needs.
template <typename T>
struct PhiAndExponential {
  T phi1, phi2, phi3, exponential;
};

namespace phi_detail {
// Inside the series radius only phi_3 is summed; phi_2 = 1/2 + z phi_3 and
// phi_1 = 1 + z phi_2 follow without cancellation (for |z| < 2 each step adds a correction
// smaller than what it corrects). For z = i theta, e^(i theta) = 1 + z phi_1 too: its
// error is absolute, ~1 ulp of 1, as that of sin and cos (the forcing needs no more).
inline constexpr int kPhi3Terms = 32;  // 2^32 / 35! ~ 4e-31: below any rounding
}  // namespace phi_detail

// Real argument: one Horner sum instead of three.
inline PhiAndExponential<double> EvaluatePhiAndExponential(double z) {
  using phi_detail::kInverseFactorial;
  if (std::abs(z) < phi_detail::kSeriesRadius) {
    double phi3 = kInverseFactorial[phi_detail::kPhi3Terms + 3];
    for (int k = phi_detail::kPhi3Terms - 1; k >= 0; --k) phi3 = phi3 * z + kInverseFactorial[k + 3];
    const double phi2 = 0.5 + z * phi3;
    const double phi1 = 1.0 + z * phi2;
    // exp itself, not 1 + z phi_1: e^z shrinks to 0.14 at z = -2, and the sum's error
    // is absolute (an ulp of 1), which would be ten ulps of the result there.
    return {phi1, phi2, phi3, std::exp(z)};
  }
  const Phi123<double> phi = EvaluatePhi(z);
  return {phi.phi1, phi.phi2, phi.phi3, std::exp(z)};
}

// Purely imaginary argument i theta: the series of phi_3(i theta) splits into two real
// series in -theta^2 (even and odd powers), a quarter of the multiplications of complex
// Horner steps, and e^(i theta) comes out of the same sums (no sincos).
inline PhiAndExponential<std::complex<double>> EvaluatePhiAndExponentialImaginary(double theta) {
  using Complex = std::complex<double>;
  using phi_detail::kInverseFactorial;
  if (std::abs(theta) < phi_detail::kSeriesRadius) {
    // phi_3(i theta) = sum_k (i theta)^k / (k + 3)! = E(u) + i theta O(u), u = -theta^2,
    // E = sum_j u^j / (2j + 3)!, O = sum_j u^j / (2j + 4)!.
    const double u = -theta * theta;
    constexpr int kHalfTerms = phi_detail::kPhi3Terms / 2;
    double even = kInverseFactorial[2 * kHalfTerms + 3];
    double odd = kInverseFactorial[2 * kHalfTerms + 4];
    for (int j = kHalfTerms - 1; j >= 0; --j) {
      even = even * u + kInverseFactorial[2 * j + 3];
      odd = odd * u + kInverseFactorial[2 * j + 4];
    }
    // Multiplying by z = i theta maps (re, im) to (-theta im, theta re).
    const double phi3_re = even, phi3_im = theta * odd;
    const double phi2_re = 0.5 - theta * phi3_im, phi2_im = theta * phi3_re;
    const double phi1_re = 1.0 - theta * phi2_im, phi1_im = theta * phi2_re;
    return {Complex(phi1_re, phi1_im), Complex(phi2_re, phi2_im), Complex(phi3_re, phi3_im),
            Complex(1.0 - theta * phi1_im, theta * phi1_re)};
  }
  const Phi123<Complex> phi = EvaluatePhi(Complex(0.0, theta));
  return {phi.phi1, phi.phi2, phi.phi3, Complex(std::cos(theta), std::sin(theta))};
}

}  // namespace gearrattle::core::internal

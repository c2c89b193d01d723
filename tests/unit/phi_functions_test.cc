// The phi functions against long-double evaluation of their definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <algorithm>

#include "phi_functions.h"

namespace gearrattle::core::internal {
namespace {

// Reference in long double (64-bit mantissa): the series near 0, where it converges
// without cancellation; the recurrence from expm1 further out (it loses a few of the 11
// extra bits, never more).
std::complex<long double> ReferencePhi(std::complex<long double> z, int n) {
  if (std::abs(z) > 1.0L) {
    std::complex<long double> phi =
        z.imag() == 0.0L ? std::complex<long double>(std::expm1(z.real())) : std::exp(z) - 1.0L;
    phi /= z;
    long double factorial = 1.0L;
    for (int k = 2; k <= n; ++k) {
      phi = (phi - 1.0L / factorial) / z;
      factorial *= k;
    }
    return phi;
  }
  std::complex<long double> sum = 0, term = 1;
  for (int k = 1; k <= n; ++k) term /= static_cast<long double>(k);
  for (int k = 0; k < 200; ++k) {
    sum += term;
    term *= z / static_cast<long double>(k + n + 1);
  }
  return sum;
}

TEST(PhiFunctions, RealArgumentsMatchLongDoubleReference) {
  for (double z : {0.0, 1e-12, -1e-6, -0.3, 1.0, -1.999, -2.0, -2.001, -7.5, -40.0}) {
    const Phi123<double> phi = EvaluatePhi(z);
    const double values[3] = {phi.phi1, phi.phi2, phi.phi3};
    for (int n = 1; n <= 3; ++n) {
      const long double expected = ReferencePhi(z, n).real();
      // Series inside |z| < 2 and the recurrence outside lose at most a couple of bits
      // at the switch radius: 1e-14 relative covers that with margin.
      EXPECT_NEAR(values[n - 1], static_cast<double>(expected),
                  1e-14 * std::abs(static_cast<double>(expected)))
          << "z = " << z << ", n = " << n;
    }
  }
}

// phi_1..3 of i theta against the reference, to accuracy on the scale of the terms the
// recurrence combines (~1/n!): where phi_n itself nearly vanishes (phi_1 at z = 2 pi i) no
// relative accuracy is possible from double arguments, and the solver only uses phi_2,
// phi_3 there.
void ExpectImaginaryPhiMatchesReference(double theta, const std::complex<double> (&values)[3]) {
  for (int n = 1; n <= 3; ++n) {
    const std::complex<long double> e = ReferencePhi({0.0L, theta}, n);
    const std::complex<double> expected(static_cast<double>(e.real()),
                                        static_cast<double>(e.imag()));
    const double scale = std::max(std::abs(expected), n == 1 ? 1.0 : n == 2 ? 0.5 : 1.0 / 6);
    EXPECT_LT(std::abs(values[n - 1] - expected), 1e-14 * scale)
        << "theta = " << theta << ", n = " << n;
  }
}

TEST(PhiFunctions, ImaginaryArgumentsMatchLongDoubleReference) {
  for (double theta : {1e-9, 0.01, 1.5, 1.999, 2.0, 2.5, 3.14159, 6.28318}) {
    const Phi123<std::complex<double>> phi = EvaluatePhi(std::complex<double>(0.0, theta));
    ExpectImaginaryPhiMatchesReference(theta, {phi.phi1, phi.phi2, phi.phi3});
  }
}

TEST(PhiFunctions, OneSumRealEvaluationAgreesWithTheThreeSeries) {
  for (double z : {0.0, 1e-12, -1e-6, -0.3, 1.0, -1.999, -2.0, -2.001, -7.5}) {
    const PhiAndExponential<double> fast = EvaluatePhiAndExponential(z);
    const double values[3] = {fast.phi1, fast.phi2, fast.phi3};
    for (int n = 1; n <= 3; ++n) {
      const double expected = static_cast<double>(ReferencePhi(z, n).real());
      // The recurrences from phi_3 add one rounding per step (|z phi_(n+1)| < 1/n! for
      // |z| < 2 keeps each step free of cancellation): 1e-14 relative, as above.
      EXPECT_NEAR(values[n - 1], expected, 1e-14 * std::abs(expected))
          << "z = " << z << ", n = " << n;
    }
  }
}

TEST(PhiFunctions, RealArithmeticImaginaryEvaluationAgreesWithTheReference) {
  for (double theta : {1e-9, 0.01, 1.5, 1.999, 2.0, 2.5, -0.7}) {
    const PhiAndExponential<std::complex<double>> fast = EvaluatePhiAndExponentialImaginary(theta);
    ExpectImaginaryPhiMatchesReference(theta, {fast.phi1, fast.phi2, fast.phi3});
    // e^(i theta) from 1 + i theta phi_1: absolute error a few ulps of 1, as sin/cos.
    EXPECT_LT(std::abs(fast.exponential - std::polar(1.0, theta)), 1e-15) << "theta = " << theta;
  }
}

}  // namespace
}  // namespace gearrattle::core::internal

// Internal: 2x2 matrices for the tangent dynamics of the (x, v) flow, and products of
// many of them kept as m e^(log_scale) with m normalized, so that the monodromy of a
// long orbit (each contact arc shrinks it by e^(-sigma s), e^(-98) per period at the
// defaults) neither underflows nor loses its direction.
#pragma once

#include <algorithm>
#include <cmath>

namespace gearrattle::core::internal {

struct Matrix2 {
  double a11 = 1.0, a12 = 0.0, a21 = 0.0, a22 = 1.0;  // the identity by default

  static Matrix2 Identity() { return {}; }
  double Trace() const { return a11 + a22; }
  double Determinant() const { return a11 * a22 - a12 * a21; }
  double MaxAbs() const {
    return std::max({std::abs(a11), std::abs(a12), std::abs(a21), std::abs(a22)});
  }
};

inline Matrix2 operator*(const Matrix2& a, const Matrix2& b) {
  return {a.a11 * b.a11 + a.a12 * b.a21, a.a11 * b.a12 + a.a12 * b.a22,
          a.a21 * b.a11 + a.a22 * b.a21, a.a21 * b.a12 + a.a22 * b.a22};
}

// m e^(log_scale).
struct ScaledMatrix2 {
  Matrix2 m;
  double log_scale = 0.0;

  // Moves the size of m into log_scale (m's largest entry becomes 1).
  void Normalize() {
    const double size = m.MaxAbs();
    if (!(size > 0.0) || !std::isfinite(size)) return;
    m = {m.a11 / size, m.a12 / size, m.a21 / size, m.a22 / size};
    log_scale += std::log(size);
  }
  // this <- left * this: the next arc (or saltation) of an orbit applied after this.
  void PreMultiply(const ScaledMatrix2& left) {
    m = left.m * m;
    log_scale += left.log_scale;
    Normalize();
  }
  double LogDeterminant() const { return std::log(std::abs(m.Determinant())) + 2.0 * log_scale; }
};

}  // namespace gearrattle::core::internal

#include "contact_motion.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gearrattle::core::internal {
namespace {

// Past this share of the forced amplitude (in every derivative) the transient is left out
// of an evaluation: 2^-60 of w^n |Z|, far below an ulp of x, v, a, jerk or snap at any
// time but a zero crossing, where it is still 1e-18 of the amplitude, an absolute error
// no comparison can see. Quiet contact (most of a non-impact period, the end of every
// long contact arc) then costs one sincos instead of two and an exp.
constexpr double kNegligibleShare = 0x1p-60;

// d/ds of e^(-sigma s) (C cos(w_d s) + D sin(w_d s)), as new (C, D).
using Coefficients = TransientCoefficients;
Coefficients Differentiate(Coefficients c, double sigma, double wd) {
  return {-sigma * c.cosine + wd * c.sine, -sigma * c.sine - wd * c.cosine};
}

}  // namespace

ContactConstants::ContactConstants(const Model& model)
    : static_deflection(model.mean_force_n / model.stiffness_n_per_m),
      gain(model.force_amplitude_n /
           std::complex<double>(model.stiffness_n_per_m -
                                    model.mass_kg * model.omega_rad_s * model.omega_rad_s,
                                model.damping_n_s_per_m * model.omega_rad_s)),
      omega(model.omega_rad_s),
      sigma(model.damping_n_s_per_m / (2.0 * model.mass_kg)),
      damped_frequency(0.0),
      natural_frequency_sq(model.stiffness_n_per_m / model.mass_kg) {
  // w_d = w_n sqrt((1 - zeta)(1 + zeta)): the product form keeps w_d > 0 for zeta just
  // below 1, where w_n^2 - sigma^2 cancels to 0.
  const double wn = std::sqrt(natural_frequency_sq);
  const double zeta = sigma / wn;
  damped_frequency = wn * std::sqrt((1.0 - zeta) * (1.0 + zeta));
}

ContactMotion::ContactMotion(const Model& model, const ContactConstants& constants, int side,
                             double theta0, double x0, double v0)
    : c_(&constants), offset_(side * model.half_backlash_m), side_(side), x0_(x0), v0_(v0) {
  phasor0_ = constants.gain * std::complex<double>(std::cos(theta0), std::sin(theta0));
  const double yp0 = constants.static_deflection + phasor0_.imag();
  const double vp0 = constants.omega * phasor0_.real();
  const double y0 = x0 - offset_;
  h0_ = y0 - yp0;
  h1_ = (v0 - vp0 + constants.sigma * h0_) / constants.damped_frequency;
  Coefficients h{h0_, h1_};
  double forced = std::abs(phasor0_);
  double weight[5];  // transient / forced amplitude, derivative by derivative
  for (int n = 0; n < 5; ++n) {
    transient_[n] = {h.cosine, h.sine};
    transient_norm_[n] = std::hypot(h.cosine, h.sine);
    forced_amplitude_[n] = forced;
    weight[n] = transient_norm_[n] / forced;
    h = Differentiate(h, constants.sigma, constants.damped_frequency);
    forced *= constants.omega;
  }
  // e^(-sigma s) w < kNegligibleShare from s = ln(w / kNegligibleShare) / sigma on.
  auto negligible_after = [&](double w) {
    if (w <= kNegligibleShare) return 0.0;
    return constants.sigma > 0.0 ? std::log(w / kNegligibleShare) / constants.sigma
                                 : std::numeric_limits<double>::infinity();
  };
  negligible_after_ = negligible_after(*std::max_element(weight, weight + 5));
  state_negligible_after_ = negligible_after(*std::max_element(weight, weight + 3));
  // e^(-sigma s) at the earlier of the two: a bound of the envelope wherever either
  // leaves the transient out (the exp only rounds; the horizons keep half their margin).
  negligible_envelope_ =
      constants.sigma > 0.0
          ? std::exp(-constants.sigma * std::min(negligible_after_, state_negligible_after_))
          : 1.0;
}

double ContactMotion::ContactHorizon(const Kinematics& k) const {
  const double forced_penetration = side_ * (c_->static_deflection + k.forced_im);
  const double transient_bound = k.envelope * transient_norm_[0];
  const double margin = forced_penetration - transient_bound;
  if (!(margin > 0.0)) return 0.0;
  const double rate = forced_amplitude_[1];
  // Half the margin is kept in reserve, far more than the rounding of these bounds.
  return rate > 0.0 ? 0.5 * margin / rate : std::numeric_limits<double>::infinity();
}

double ContactMotion::DerivativeBound(int n, const Kinematics& k) const {
  return forced_amplitude_[n] + k.envelope * transient_norm_[n];
}

double ContactMotion::QuietHorizon(const Kinematics& k) const {
  double horizon = ContactHorizon(k);
  if (!(horizon > 0.0)) return 0.0;
  const double w = c_->omega;
  const double envelope = k.envelope;
  // Forced parts of v, a and jerk: w Re p, -w^2 Im p, -w^3 Re p; each changes at most at
  // the rate of the next derivative's amplitude, w^(n+1) |p|.
  const double forced[3] = {w * k.forced_re, -w * w * k.forced_im, -w * w * w * k.forced_re};
  for (int n = 1; n <= 3; ++n) {
    const double margin = std::abs(forced[n - 1]) - envelope * transient_norm_[n];
    if (!(margin > 0.0)) return 0.0;
    // Half the margin is kept in reserve, as in ContactHorizon.
    const double rate = forced_amplitude_[n + 1];
    if (rate > 0.0) horizon = std::min(horizon, 0.5 * margin / rate);
  }
  return horizon;
}

Kinematics ContactMotion::At(double s) const { return Evaluate(s, negligible_after_); }

Kinematics ContactMotion::StateAt(double s) const {
  return Evaluate(s, state_negligible_after_);
}

Kinematics ContactMotion::Evaluate(double s, double negligible_after) const {
  const double w = c_->omega;
  const std::complex<double> p =
      phasor0_ * std::complex<double>(std::cos(w * s), std::sin(w * s));
  Kinematics k;
  k.x = offset_ + c_->static_deflection + p.imag();
  k.v = w * p.real();
  k.a = -w * w * p.imag();
  k.jerk = -w * w * w * p.real();
  k.snap = w * w * w * w * p.imag();
  k.forced_re = p.real();
  k.forced_im = p.imag();
  k.envelope = negligible_envelope_;
  if (s < negligible_after) {
    const double envelope = std::exp(-c_->sigma * s);
    k.envelope = envelope;
    const double cs = envelope * std::cos(c_->damped_frequency * s);
    const double sn = envelope * std::sin(c_->damped_frequency * s);
    auto transient = [&](int n) { return transient_[n].cosine * cs + transient_[n].sine * sn; };
    k.x += transient(0);
    k.v += transient(1);
    k.a += transient(2);
    k.jerk += transient(3);
    k.snap += transient(4);
  }
  if (s == 0.0) {
    // The start state itself, not its reconstruction from the two parts (which can
    // differ in the last bit): arcs then join without a seam.
    k.x = x0_;
    k.v = v0_;
  }
  return k;
}

}  // namespace gearrattle::core::internal

// Closed-form motion in contact on either side. With y = x - side b the equation is the
// same on both sides:
//
//   m y'' + c y' + k y = F_m + F_p sin(theta_0 + w s),
//
// solved as a periodic particular part plus an underdamped homogeneous part,
//
//   y_p(s) = F_m / k + Im[Z e^(i (theta_0 + w s))],  Z = F_p / (k - m w^2 + i c w),
//   y_h(s) = e^(-sigma s) (C cos(w_d s) + D sin(w_d s)),
//
// sigma = zeta w_n, w_d = w_n sqrt(1 - zeta^2). Engine-order harmonics F_j sin(j w t +
// phi_j) add their own periodic parts Im[Z_j e^(i (theta_j0 + j w s))], Z_j = F_j /
// (k - m (j w)^2 + i c j w), to y_p (the region is linear). Both parts are of the size
// of the mesh deflection, so nothing cancels. Derivatives come from the closed forms (not from the
// force balance, which would subtract forces of 1e3 N to get accelerations of 1 m/s^2).
#pragma once

#include <complex>
#include <vector>

#include "exponential_integrals.h"
#include "gearrattle/model.h"
#include "kinematics.h"
#include "propagator.h"

namespace gearrattle::core::internal {

// e^(-sigma s) (cosine cos(w_d s) + sine sin(w_d s)): the transient or one of its
// derivatives.
struct TransientCoefficients {
  double cosine, sine;
};

// One extra harmonic's part of the contact solution.
struct HarmonicGain {
  double frequency;            // j w
  double phase;                // phi_j
  double amplitude;            // F_j
  std::complex<double> gain;   // Z_j
};

// Per-model constants of the contact solution, computed once.
struct ContactConstants {
  explicit ContactConstants(const Model& model);
  // With the mesh stiffness `stiffness` in place of the model's (one level of a
  // time-varying stiffness; the damping stays the model's).
  ContactConstants(const Model& model, double stiffness);
  double static_deflection;   // F_m / k
  double mean_force, force_amplitude;  // F_m, F_p
  std::complex<double> gain;  // Z
  double omega, sigma, damped_frequency, natural_frequency_sq;
  std::vector<HarmonicGain> harmonics;  // the model's orders >= 2
};

class ContactSampleWalk;

class ContactMotion {
 public:
  // side = +1 (driving, x >= b) or -1 (driven, x <= -b); theta0 = forcing phase at s = 0,
  // tau0 the time in the period there (the harmonics' phases are j w tau0 + phi_j).
  ContactMotion(const Model& model, const ContactConstants& constants, int side,
                double theta0, double x0, double v0, double tau0);

  Kinematics At(double s) const;

  // int F x' ds and int x'^2 ds over [0, span] in closed form (exponential_integrals.h):
  // x' is the transient's decaying oscillation plus the forced harmonics, F the mean force
  // plus the same harmonics; x_end = x(span), for int F_m x' = F_m (x(span) - x(0)).
  ArcPowerIntegrals PowerIntegrals(double span, double x_end) const;

  // The bounds below take At(s) (its forced phasor and envelope), not s.
  // A time H such that the teeth provably stay in contact on [s, s + H]: the forced part
  // moves at most w |Z| H, the homogeneous part is bounded by its decaying envelope.
  // Zero when no such guarantee holds. Lets the switch search stride over the long
  // quasi-static stretches of contact when no turning points are wanted.
  double ContactHorizon(const Kinematics& at_s) const;
  // Like ContactHorizon, and moreover v, a and the jerk provably keep their signs on
  // [s, s + H]: no turning point of x, v or a lies there either, so the search for them
  // (the orbit metrics) may stride too. Each part q = q_p + q_h is bounded the same way:
  // q_p moves at most w^(n+1) |Z| H, |q_h| is at most its decaying envelope.
  double QuietHorizon(const Kinematics& at_s) const;
  // A bound on |d^n x / dt^n| over [s, infinity) (1 <= n <= 4): the forced part's amplitude
  // w^n |Z| plus the transient's envelope. n = 2, 3, 4 bound the curvature of x, v and a
  // between two samples.
  double DerivativeBound(int n, const Kinematics& at_s) const;
  // Bounds on x, v and a over [s, s + span]: each forced part moves at most at the rate
  // of the next derivative's amplitude (as in QuietHorizon), the transient stays within
  // its decaying envelope.
  MotionRanges StretchRanges(const Kinematics& at_s, double span) const;

 private:
  friend class ContactSampleWalk;
  void AddHarmonics(double s, Kinematics* k) const;
  // x, v and a (a sample's; nothing else is filled) from the forced phasor Z e^(i
  // theta(s)), the transient's e^((-sigma + i w_d) s) and the harmonics' phasors.
  Kinematics FromPhasors(std::complex<double> forced, std::complex<double> transient,
                         const std::complex<double>* harmonics) const;

  const ContactConstants* c_;
  double offset_;                // side * b
  std::complex<double> phasor0_; // Z e^(i theta0)
  int side_;
  double tau0_;
  std::complex<double> unit0_;   // e^(i theta0)
  double x0_, v0_;
  double h0_, h1_;               // C, D of y_h
  // (C, D) of the n-th derivative of y_h, n = 0..4.
  TransientCoefficients transient_[5];
  // |(C, D)| of the n-th derivative of y_h and w^n |Z|, n = 0..4: the bounds above are
  // evaluated in the search's inner loop, and only their decay factor varies there.
  double transient_norm_[5];
  double forced_amplitude_[5];
  // Z_j e^(i theta_j0) of the extra harmonics (empty for the paper's model).
  std::vector<std::complex<double>> harmonic_phasors0_;
};

// An arc's samples, equally spaced in s: each from the one before by the rotations
// e^(i w h), e^((-sigma + i w_d) h) and e^(i j w h) of the motion's phasors (a few
// multiplications instead of two sines and cosines and an exponential), restarted on the
// closed form every kAnchorSteps steps and wherever the spacing changes, so that the
// recurrence's rounding (an ulp or two a step) stays within ~1e-14 of the motion's size.
// For samples only: the searches, and so the motion itself, evaluate At.
class ContactSampleWalk {
 public:
  static constexpr int kAnchorSteps = 32;
  explicit ContactSampleWalk(const ContactMotion& motion) : motion_(motion) {}
  // x, v and a at s (nothing else is filled).
  Kinematics At(double s);

 private:
  void Anchor(double s);
  void SetTurns(double step);
  const ContactMotion& motion_;
  double s_ = 0.0, step_ = 0.0;
  int steps_ = -1;  // since the anchor; -1 before the first
  std::complex<double> forced_, transient_, forced_turn_, transient_turn_;
  std::vector<std::complex<double>> harmonics_, harmonic_turns_;
};

}  // namespace gearrattle::core::internal

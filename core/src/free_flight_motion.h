// Closed-form motion in free flight, |x| < b, for both damping laws:
//
//   m x'' + c_f x' = F(t),  c_f = 0 (non-linear damping) or c_m (linear damping).
//
// With a = -c_f / m, b = i w, s the time since the segment started at phase theta_0,
// and F_0 = F(t_0), the solution is written as increments that vanish at s = 0:
//
//   v(s) = v_0 e^(a s) + (F_0 / m) s phi_1(a s) + (F_p / m) Im[e^(i theta_0) K_1(s)]
//   x(s) = x_0 + v_0 s phi_1(a s) + (F_0 / m) s^2 phi_2(a s) + (F_p / m) Im[e^(i theta_0) K_2(s)]
//   K_n(s) = s^(n+1) b (b phi_(n+1)(b s) - a phi_(n+1)(a s)) / (b - a)
//
// K_n is a divided difference of z phi_(n+1)(z s) between a (real) and b (imaginary);
// the two are orthogonal in the complex plane, so |b - a| >= max(|a|, |b|) and the
// difference never cancels. For a = 0 it reduces to the undamped forms
// x = x_0 + v_0 s + F_0 s^2 / 2m + (F_p / m w^2)(cos theta_0 (phi - sin phi)
// - sin theta_0 (cos phi - 1 + phi^2/2)), phi = w s. Each extra harmonic F_j sin(j w t +
// phi_j) adds its own (F_j / m) Im[e^(i theta_j0) K_n] with b = i j w (the region is
// linear), and F_0 is the whole force at the start.
#pragma once

#include <complex>
#include <limits>
#include <vector>

#include "gearrattle/model.h"
#include "kinematics.h"

namespace gearrattle::core::internal {

class FreeFlightMotion {
 public:
  // theta0 = w tau0 + phi_0 is the forcing phase at the segment start, tau0 the time in
  // the period there (the extra harmonics' phases are j w tau0 + phi_j).
  FreeFlightMotion(const Model& model, double theta0, double x0, double v0, double tau0);

  Kinematics At(double s) const;
  double initial_velocity() const { return v0_; }
  // Free flight has no cheap guarantee of staying inside the gap; see ContactMotion.
  double ContactHorizon(const Kinematics& /*at_s*/) const { return 0.0; }
  double QuietHorizon(const Kinematics& /*at_s*/) const { return 0.0; }
  // None is known (the free-flight cuts are rigorous on their own): the critical points
  // of free flight are always searched.
  double DerivativeBound(int /*n*/, const Kinematics& /*at_s*/) const {
    return std::numeric_limits<double>::infinity();
  }

 private:
  // One extra harmonic's constants for this segment.
  struct Harmonic {
    double frequency;              // j w
    double amplitude;              // F_j
    std::complex<double> scale;    // b_j / (b_j - a)
    std::complex<double> phase0;   // e^(i theta_j0)
  };
  // Adds the harmonics' parts to v, x and the force, its rate and curvature at s.
  void AddHarmonics(double s, double real_phi2, double real_phi3, Kinematics* k,
                    double force[3]) const;

  double inverse_mass_;
  double damping_;        // c_f
  double decay_rate_;     // a = -c_f / m
  double omega_;
  double mean_force_;
  double force_amplitude_;
  bool damped_;                  // c_f != 0: the real phi functions are not constants
  std::complex<double> scale_;   // b / (b - a), per segment constant
  std::complex<double> phase0_;  // e^(i theta0)
  double force0_;                // F(t0)
  double x0_, v0_;
  std::vector<Harmonic> harmonics_;
};

}  // namespace gearrattle::core::internal

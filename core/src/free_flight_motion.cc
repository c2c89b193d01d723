#include "free_flight_motion.h"

#include <cmath>

#include "phi_functions.h"

namespace gearrattle::core::internal {

FreeFlightMotion::FreeFlightMotion(const Model& model, double theta0, double x0, double v0,
                                   double tau0)
    : inverse_mass_(1.0 / model.mass_kg),
      damping_(model.DampingIn(Region::kFreeFlight)),
      decay_rate_(-damping_ / model.mass_kg),
      omega_(model.omega_rad_s),
      mean_force_(model.mean_force_n),
      force_amplitude_(model.force_amplitude_n),
      damped_(damping_ != 0.0),
      scale_(std::complex<double>(0.0, omega_) / std::complex<double>(-decay_rate_, omega_)),
      phase0_(std::cos(theta0), std::sin(theta0)),
      force0_(model.mean_force_n + model.force_amplitude_n * std::sin(theta0)),
      x0_(x0),
      v0_(v0) {
  for (const ForceHarmonic& h : model.harmonics) {
    const double w = h.order * model.BaseFrequency();
    const double theta = w * tau0 + h.phase_rad;
    harmonics_.push_back({w, h.amplitude_n,
                          std::complex<double>(0.0, w) / std::complex<double>(-decay_rate_, w),
                          std::complex<double>(std::cos(theta), std::sin(theta))});
    force0_ += h.amplitude_n * std::sin(theta);
  }
}

void FreeFlightMotion::AddHarmonics(double s, double real_phi2, double real_phi3, Kinematics* k,
                                    double force[3]) const {
  using Complex = std::complex<double>;
  for (const Harmonic& h : harmonics_) {
    const Complex b(0.0, h.frequency);
    const PhiAndExponential<Complex> phi = EvaluatePhiAndExponentialImaginary(h.frequency * s);
    const Complex k1 = s * s * h.scale * (b * phi.phi2 - decay_rate_ * real_phi2);
    const Complex k2 = s * s * s * h.scale * (b * phi.phi3 - decay_rate_ * real_phi3);
    const double fj_over_m = h.amplitude * inverse_mass_;
    k->v += fj_over_m * std::imag(h.phase0 * k1);
    k->x += fj_over_m * std::imag(h.phase0 * k2);
    const Complex phasor = h.phase0 * phi.exponential;
    force[0] += h.amplitude * phasor.imag();
    force[1] += h.amplitude * h.frequency * phasor.real();
    force[2] -= h.amplitude * h.frequency * h.frequency * phasor.imag();
  }
}

Kinematics FreeFlightMotion::At(double s) const {
  using Complex = std::complex<double>;
  const double as = decay_rate_ * s;
  const Complex b(0.0, omega_);
  // Undamped (non-linear damping in the gap): phi_n(0) = 1 / n!, e^0 = 1.
  const PhiAndExponential<double> real_phi =
      damped_ ? EvaluatePhiAndExponential(as) : PhiAndExponential<double>{1.0, 0.5, 1.0 / 6.0, 1.0};
  const PhiAndExponential<Complex> imag_phi = EvaluatePhiAndExponentialImaginary(omega_ * s);

  // K_1 and K_2 (see the header); b - a != 0 because w > 0.
  const Complex k1 = s * s * scale_ * (b * imag_phi.phi2 - decay_rate_ * real_phi.phi2);
  const Complex k2 = s * s * s * scale_ * (b * imag_phi.phi3 - decay_rate_ * real_phi.phi3);

  const double f0_over_m = force0_ * inverse_mass_;
  const double fp_over_m = force_amplitude_ * inverse_mass_;

  Kinematics k;
  k.v = v0_ * real_phi.exponential + f0_over_m * s * real_phi.phi1 +
        fp_over_m * std::imag(phase0_ * k1);
  k.x = x0_ + v0_ * s * real_phi.phi1 + f0_over_m * s * s * real_phi.phi2 +
        fp_over_m * std::imag(phase0_ * k2);

  // Forcing at s from the rotated phasor: e^(i theta) = e^(i theta0) e^(i w s).
  const Complex phasor = phase0_ * imag_phi.exponential;
  double force[3] = {mean_force_ + force_amplitude_ * phasor.imag(),
                     force_amplitude_ * omega_ * phasor.real(),
                     -force_amplitude_ * omega_ * omega_ * phasor.imag()};
  if (!harmonics_.empty()) AddHarmonics(s, real_phi.phi2, real_phi.phi3, &k, force);
  k.a = (force[0] - damping_ * k.v) * inverse_mass_;
  k.jerk = (force[1] - damping_ * k.a) * inverse_mass_;
  k.snap = (force[2] - damping_ * k.jerk) * inverse_mass_;
  return k;
}

}  // namespace gearrattle::core::internal

#include "contact_motion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace gearrattle::core::internal {
namespace {

// d/ds of e^(-sigma s) (C cos(w_d s) + D sin(w_d s)), as new (C, D).
using Coefficients = TransientCoefficients;
Coefficients Differentiate(Coefficients c, double sigma, double wd) {
  return {-sigma * c.cosine + wd * c.sine, -sigma * c.sine - wd * c.cosine};
}

}  // namespace

ContactConstants::ContactConstants(const Model& model)
    : ContactConstants(model, model.stiffness_n_per_m) {}

ContactConstants::ContactConstants(const Model& model, double stiffness)
    : static_deflection(model.mean_force_n / stiffness),
      mean_force(model.mean_force_n),
      force_amplitude(model.force_amplitude_n),
      gain(model.force_amplitude_n /
           std::complex<double>(stiffness - model.mass_kg * model.omega_rad_s * model.omega_rad_s,
                                model.damping_n_s_per_m * model.omega_rad_s)),
      omega(model.omega_rad_s),
      sigma(model.damping_n_s_per_m / (2.0 * model.mass_kg)),
      damped_frequency(0.0),
      natural_frequency_sq(stiffness / model.mass_kg) {
  // w_d = w_n sqrt((1 - zeta)(1 + zeta)): the product form keeps w_d > 0 for zeta just
  // below 1, where w_n^2 - sigma^2 cancels to 0.
  const double wn = std::sqrt(natural_frequency_sq);
  const double zeta = sigma / wn;
  damped_frequency = wn * std::sqrt((1.0 - zeta) * (1.0 + zeta));
  for (const ForceHarmonic& h : model.harmonics) {
    const double w = h.order * model.BaseFrequency();
    harmonics.push_back({w, h.phase_rad, h.amplitude_n,
                         h.amplitude_n / std::complex<double>(stiffness - model.mass_kg * w * w,
                                             model.damping_n_s_per_m * w)});
  }
}

ContactMotion::ContactMotion(const Model& model, const ContactConstants& constants, int side,
                             double theta0, double x0, double v0, double tau0)
    : c_(&constants), offset_(side * model.half_backlash_m), side_(side), tau0_(tau0),
      unit0_(std::cos(theta0), std::sin(theta0)), x0_(x0), v0_(v0) {
  phasor0_ = constants.gain * unit0_;
  double yp0 = constants.static_deflection + phasor0_.imag();
  double vp0 = constants.omega * phasor0_.real();
  double harmonic_amplitude[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  for (const HarmonicGain& h : constants.harmonics) {
    const double theta = h.frequency * tau0 + h.phase;
    const std::complex<double> p = h.gain * std::complex<double>(std::cos(theta), std::sin(theta));
    harmonic_phasors0_.push_back(p);
    yp0 += p.imag();
    vp0 += h.frequency * p.real();
    double bound = std::abs(p);
    for (int n = 0; n < 5; ++n, bound *= h.frequency) harmonic_amplitude[n] += bound;
  }
  const double y0 = x0 - offset_;
  h0_ = y0 - yp0;
  h1_ = (v0 - vp0 + constants.sigma * h0_) / constants.damped_frequency;
  Coefficients h{h0_, h1_};
  double forced = std::abs(phasor0_);
  for (int n = 0; n < 5; ++n) {
    transient_[n] = {h.cosine, h.sine};
    transient_norm_[n] = std::hypot(h.cosine, h.sine);
    forced_amplitude_[n] = forced + harmonic_amplitude[n];
    h = Differentiate(h, constants.sigma, constants.damped_frequency);
    forced *= constants.omega;
  }
}

double ContactMotion::ContactHorizon(const Kinematics& k) const {
  const double forced_penetration =
      side_ * (c_->static_deflection + k.forced_im + k.harmonic_forced[0]);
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

MotionRanges ContactMotion::StretchRanges(const Kinematics& k, double span) const {
  const double w = c_->omega;
  const double forced[3] = {offset_ + c_->static_deflection + k.forced_im + k.harmonic_forced[0],
                            w * k.forced_re + k.harmonic_forced[1],
                            -w * w * k.forced_im + k.harmonic_forced[2]};
  ValueRange ranges[3];
  for (int n = 0; n < 3; ++n) {
    const double radius = forced_amplitude_[n + 1] * span + k.envelope * transient_norm_[n];
    ranges[n] = PaddedRange(forced[n] - radius, forced[n] + radius);
  }
  return {ranges[0], ranges[1], ranges[2], /*x_turning_point=*/true};
}

double ContactMotion::QuietHorizon(const Kinematics& k) const {
  double horizon = ContactHorizon(k);
  if (!(horizon > 0.0)) return 0.0;
  const double w = c_->omega;
  const double envelope = k.envelope;
  // Forced parts of v, a and jerk: w Re p, -w^2 Im p, -w^3 Re p; each changes at most at
  // the rate of the next derivative's amplitude, w^(n+1) |p|.
  const double forced[3] = {w * k.forced_re + k.harmonic_forced[1],
                            -w * w * k.forced_im + k.harmonic_forced[2],
                            -w * w * w * k.forced_re + k.harmonic_forced[3]};
  for (int n = 1; n <= 3; ++n) {
    const double margin = std::abs(forced[n - 1]) - envelope * transient_norm_[n];
    if (!(margin > 0.0)) return 0.0;
    // Half the margin is kept in reserve, as in ContactHorizon.
    const double rate = forced_amplitude_[n + 1];
    if (rate > 0.0) horizon = std::min(horizon, 0.5 * margin / rate);
  }
  return horizon;
}

// The extra harmonics' periodic parts: q_j = Z_j e^(i (theta_j0 + j w s)), whose n-th
// derivative is Im[(i j w)^n q_j]: x Im q, v jw Re q, a -(jw)^2 Im q, ...
void ContactMotion::AddHarmonics(double s, Kinematics* k) const {
  double parts[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  for (std::size_t j = 0; j < harmonic_phasors0_.size(); ++j) {
    const double w = c_->harmonics[j].frequency;
    const std::complex<double> q =
        harmonic_phasors0_[j] * std::complex<double>(std::cos(w * s), std::sin(w * s));
    parts[0] += q.imag();
    parts[1] += w * q.real();
    parts[2] -= w * w * q.imag();
    parts[3] -= w * w * w * q.real();
    parts[4] += w * w * w * w * q.imag();
  }
  for (int n = 0; n < 4; ++n) k->harmonic_forced[n] = parts[n];
  k->x += parts[0];
  k->v += parts[1];
  k->a += parts[2];
  k->jerk += parts[3];
  k->snap += parts[4];
}

Kinematics ContactMotion::At(double s) const {
  const double w = c_->omega;
  const std::complex<double> p =
      phasor0_ * std::complex<double>(std::cos(w * s), std::sin(w * s));
  const double envelope = std::exp(-c_->sigma * s);
  const double cs = std::cos(c_->damped_frequency * s);
  const double sn = std::sin(c_->damped_frequency * s);
  auto transient = [&](int n) {
    return envelope * (transient_[n].cosine * cs + transient_[n].sine * sn);
  };
  Kinematics k;
  k.x = offset_ + c_->static_deflection + p.imag() + transient(0);
  k.v = w * p.real() + transient(1);
  k.a = -w * w * p.imag() + transient(2);
  k.jerk = -w * w * w * p.real() + transient(3);
  k.snap = w * w * w * w * p.imag() + transient(4);
  k.forced_re = p.real();
  k.forced_im = p.imag();
  k.envelope = envelope;
  if (!harmonic_phasors0_.empty()) AddHarmonics(s, &k);
  if (s == 0.0) {
    // The start state itself, not its reconstruction from the two parts (which can
    // differ in the last bit): arcs then join without a seam.
    k.x = x0_;
    k.v = v0_;
  }
  return k;
}

Kinematics ContactMotion::FromPhasors(std::complex<double> p, std::complex<double> transient,
                                      const std::complex<double>* harmonics) const {
  const double w = c_->omega;
  auto part = [&](int n) {
    return transient_[n].cosine * transient.real() + transient_[n].sine * transient.imag();
  };
  Kinematics k;
  k.x = offset_ + c_->static_deflection + p.imag() + part(0);
  k.v = w * p.real() + part(1);
  k.a = -w * w * p.imag() + part(2);
  for (std::size_t j = 0; j < harmonic_phasors0_.size(); ++j) {
    const double wj = c_->harmonics[j].frequency;
    const std::complex<double> q = harmonics[j];
    k.x += q.imag();
    k.v += wj * q.real();
    k.a -= wj * wj * q.imag();
  }
  return k;
}

void ContactSampleWalk::Anchor(double s) {
  const ContactMotion& m = motion_;
  forced_ = m.phasor0_ * std::polar(1.0, m.c_->omega * s);
  transient_ = std::polar(std::exp(-m.c_->sigma * s), m.c_->damped_frequency * s);
  harmonics_.resize(m.harmonic_phasors0_.size());
  for (std::size_t j = 0; j < harmonics_.size(); ++j) {
    harmonics_[j] = m.harmonic_phasors0_[j] * std::polar(1.0, m.c_->harmonics[j].frequency * s);
  }
  s_ = s;
  steps_ = 0;
}

void ContactSampleWalk::SetTurns(double step) {
  const ContactMotion& m = motion_;
  step_ = step;
  forced_turn_ = std::polar(1.0, m.c_->omega * step);
  transient_turn_ = std::polar(std::exp(-m.c_->sigma * step), m.c_->damped_frequency * step);
  harmonic_turns_.resize(harmonics_.size());
  for (std::size_t j = 0; j < harmonics_.size(); ++j) {
    harmonic_turns_[j] = std::polar(1.0, m.c_->harmonics[j].frequency * step);
  }
}

Kinematics ContactSampleWalk::At(double s) {
  const double step = s - s_;
  auto walks_by = [&] { return step > 0.0 && std::abs(step - step_) <= 1e-9 * step_; };
  // The first step after an anchor sets the rotations (kept while the spacing stays).
  if (steps_ == 0 && step > 0.0 && !walks_by()) SetTurns(step);
  if (steps_ >= 0 && steps_ < kAnchorSteps && walks_by()) {
    forced_ *= forced_turn_;
    transient_ *= transient_turn_;
    for (std::size_t j = 0; j < harmonics_.size(); ++j) harmonics_[j] *= harmonic_turns_[j];
    s_ = s;
    ++steps_;
  } else {
    Anchor(s);
    if (s == 0.0) return motion_.At(0.0);  // the start state itself, as At gives it
  }
  return motion_.FromPhasors(forced_, transient_, harmonics_.data());
}

ArcPowerIntegrals ContactMotion::PowerIntegrals(double span, double x_end) const {
  using Complex = std::complex<double>;
  // x' = Re[(C' - i D') e^((-sigma + i w_d) s)] + Re[w Z e^(i theta0) e^(i w s)] + the
  // harmonics' Re[w_j Z_j e^(i theta_j0) e^(i w_j s)]; F - F_m = Re[-i F_p e^(i theta0)
  // e^(i w s)] + the harmonics' Re[-i F_j e^(i theta_j0) e^(i w_j s)].
  constexpr int kInline = 4;  // the paper's single harmonic and up to two engine orders
  const std::size_t harmonics = harmonic_phasors0_.size();
  ExponentialTerm inline_velocity[kInline], inline_force[kInline];
  std::vector<ExponentialTerm> heap_velocity, heap_force;
  ExponentialTerm* velocity = inline_velocity;
  ExponentialTerm* force = inline_force;
  if (harmonics + 2 > kInline) {
    heap_velocity.resize(harmonics + 2);
    heap_force.resize(harmonics + 1);
    velocity = heap_velocity.data();
    force = heap_force.data();
  }
  const Complex minus_i(0.0, -1.0);
  velocity[0] = {Complex(transient_[1].cosine, -transient_[1].sine),
                 Complex(-c_->sigma, c_->damped_frequency)};
  velocity[1] = {c_->omega * phasor0_, Complex(0.0, c_->omega)};
  force[0] = {minus_i * c_->force_amplitude * unit0_, Complex(0.0, c_->omega)};
  for (std::size_t j = 0; j < harmonics; ++j) {
    const HarmonicGain& h = c_->harmonics[j];
    const double theta = h.frequency * tau0_ + h.phase;
    velocity[j + 2] = {h.frequency * harmonic_phasors0_[j], Complex(0.0, h.frequency)};
    force[j + 1] = {minus_i * h.amplitude * Complex(std::cos(theta), std::sin(theta)),
                    Complex(0.0, h.frequency)};
  }
  const int velocity_terms = static_cast<int>(harmonics) + 2;
  ArcPowerIntegrals integrals;
  integrals.velocity_squared = IntegralOfSquare(velocity, velocity_terms, span);
  integrals.force_velocity = c_->mean_force * (x_end - x0_);
  for (int f = 0; f <= static_cast<int>(harmonics); ++f) {
    for (int v = 0; v < velocity_terms; ++v) {
      integrals.force_velocity += IntegralOfProduct(force[f], velocity[v], span);
    }
  }
  return integrals;
}

}  // namespace gearrattle::core::internal

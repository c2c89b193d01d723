#include "gearrattle/model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "gearrattle/input_error.h"
#include "loose_gear.h"
#include "mesh_cycle.h"

namespace gearrattle::core {
namespace {

constexpr double kPi = std::numbers::pi;

// Outside this band of w / w_n the closed forms stay exact but the switch search needs
// too many steps per period (below) or the model stops being about rattle (above);
// both bounds are far from any gearbox (the defaults sit at 3.2e-3).
constexpr double kMinFrequencyRatio = 1e-6;
constexpr double kMaxFrequencyRatio = 1e3;
constexpr double kCriticalDampingMargin = 1e-12;
// Engine orders beyond this are far past any gearbox excitation, and each costs the
// closed forms one more phasor per evaluation.
constexpr int kMaxHarmonicOrder = 64;
// In units of the base frequency: kMaxHarmonicOrder times the most forcing cycles per
// period, or the highest transmission-error order times the most mesh cycles
// (mesh_cycle.cc), whichever is larger.
constexpr int kMaxBaseOrder = 2048;
using internal::kMaxForcingCycles;
using internal::kMaxFourierTerms;
using internal::kMaxMeshCycles;

double BaseRadius(double module_mm, int teeth, double pressure_angle_deg) {
  return module_mm * 1e-3 * teeth * std::cos(pressure_angle_deg * kPi / 180.0) / 2.0;
}

void CheckGearPair(const GearPairSpec& g, ViolationCollector* v) {
  v->RequireIntInRange("model.gear_pair.pinion_teeth", g.pinion_teeth, 1, 100000);
  v->RequireIntInRange("model.gear_pair.gear_teeth", g.gear_teeth, 1, 100000);
  v->RequireInRange("model.gear_pair.module_mm", g.module_mm, 1e-3, 1e3, true);
  // A pressure angle of 90 degrees would make the base circles vanish.
  if (!(std::isfinite(g.pressure_angle_deg) && g.pressure_angle_deg >= 0.0 &&
        g.pressure_angle_deg < 80.0)) {
    v->Add("model.gear_pair.pressure_angle_deg", FormatDouble(g.pressure_angle_deg), "in [0, 80)");
  }
  v->RequirePositive("model.gear_pair.pinion_inertia_kg_m2", g.pinion_inertia_kg_m2);
  v->RequirePositive("model.gear_pair.gear_inertia_kg_m2", g.gear_inertia_kg_m2);
  v->RequirePositive("model.gear_pair.half_backlash_m", g.half_backlash_m);
  v->RequirePositive("model.gear_pair.mesh_stiffness_n_per_m", g.mesh_stiffness_n_per_m);
  v->RequireInRange("model.gear_pair.damping_ratio", g.damping_ratio, 0.0, 1.0, false);
}

// Resolves F_m and F_p (and possibly a phase shift of pi for a negative torque
// amplitude) from whichever form the loading was given in.
void ResolveForces(const LoadingSpec& l, double pinion_inertia, double gear_inertia,
                   double rp, double rg, ViolationCollector* v, Model* model) {
  if (l.torques.has_value()) {
    if (l.load_ratio.has_value()) {
      v->Add("model.loading.forces.load_ratio", FormatDouble(*l.load_ratio),
             "unset when torques are given (they fix F_m and F_p)");
    }
    if (l.force_amplitude_n.has_value()) {
      v->Add("model.loading.forces.force_amplitude_n", FormatDouble(*l.force_amplitude_n),
             "unset when torques are given (they fix F_m and F_p)");
    }
    const TorqueLoading& t = *l.torques;
    bool ok = v->RequireFinite("model.loading.torques.driving_mean_nm", t.driving_mean_nm);
    ok &= v->RequireFinite("model.loading.torques.driving_amplitude_nm", t.driving_amplitude_nm);
    ok &= v->RequireFinite("model.loading.torques.load_mean_nm", t.load_mean_nm);
    ok &= v->RequireFinite("model.loading.torques.load_amplitude_nm", t.load_amplitude_nm);
    if (!ok) return;
    // Paper eq. 5 and 6 (eq. 5 prints T_am for T_dm).
    const double denominator = gear_inertia * rp * rp + pinion_inertia * rg * rg;
    model->mean_force_n =
        (gear_inertia * rp * t.driving_mean_nm + pinion_inertia * rg * t.load_mean_nm) /
        denominator;
    double amplitude = (gear_inertia * rp * t.driving_amplitude_nm +
                        pinion_inertia * rg * t.load_amplitude_nm) /
                       denominator;
    if (amplitude < 0.0) {  // the same excitation, half a period later
      amplitude = -amplitude;
      model->phase_rad += kPi;
    }
    if (!(amplitude > 0.0)) {
      v->AddDerived("model.loading.torques", "F_p (eq. 6)", FormatDouble(amplitude),
                    "non-zero: amplitudes whose force amplitude does not vanish");
    }
    model->force_amplitude_n = amplitude;
    return;
  }

  if (!v->RequireFinite("model.loading.forces.mean_force_n", l.mean_force_n)) return;
  model->mean_force_n = l.mean_force_n;
  if (l.load_ratio.has_value() && l.force_amplitude_n.has_value()) {
    v->Add("model.loading.forces.force_amplitude_n", FormatDouble(*l.force_amplitude_n),
           "unset when load_ratio is given (give one of the two)");
    return;
  }
  if (l.force_amplitude_n.has_value()) {
    if (v->RequirePositive("model.loading.forces.force_amplitude_n", *l.force_amplitude_n)) {
      model->force_amplitude_n = *l.force_amplitude_n;
    }
    return;
  }
  const double alpha = l.load_ratio.value_or(kDefaultLoadRatio);
  if (!std::isfinite(alpha) || alpha == 0.0) {
    v->Add("model.loading.forces.load_ratio", FormatDouble(alpha),
           "finite and non-zero (for F_m = 0 give force_amplitude_n instead)");
    return;
  }
  if (l.mean_force_n == 0.0) {
    v->Add("model.loading.forces.mean_force_n", "0",
           "non-zero when load_ratio is given (F_p = |F_m / alpha|); give force_amplitude_n "
           "for a zero mean load");
    return;
  }
  if ((alpha > 0.0) != (l.mean_force_n > 0.0)) {
    v->Add("model.loading.forces.load_ratio", FormatDouble(alpha),
           "of the same sign as model.loading.forces.mean_force_n (alpha = F_m / F_p, F_p > 0)");
    return;
  }
  model->force_amplitude_n = std::abs(l.mean_force_n / alpha);
}

// A harmonic of order 1 replaces F_p sin(w t + phi_0) by A sin(w t + P): true when one is
// given (and then sets F_p and phi_0), with the conflicts it has recorded in `v`.
bool ResolvesAmplitudeFromHarmonic(const LoadingSpec& l, ViolationCollector* v, Model* model) {
  for (std::size_t i = 0; i < l.harmonics.size(); ++i) {
    const HarmonicSpec& h = l.harmonics[i];
    if (h.order != 1) continue;
    const std::string field = "model.loading.harmonics[" + std::to_string(i) + "]";
    if (l.load_ratio || l.force_amplitude_n) {
      v->Add(field + ".order", "1",
             "above 1 when load_ratio or force_amplitude_n gives F_p (order 1 replaces it)");
    }
    if (l.phase_rad != 0.0) {
      v->Add("model.loading.phase_rad", FormatDouble(l.phase_rad),
             "0 when a harmonic of order 1 gives the phase");
    }
    if (v->RequirePositive(field + ".amplitude", h.amplitude) &&
        v->RequireFinite(field + ".phase_rad", h.phase_rad)) {
      model->force_amplitude_n = h.amplitude;
      model->phase_rad = std::remainder(h.phase_rad, 2.0 * kPi);
    }
    return true;
  }
  return false;
}

}  // namespace

namespace internal {

void AddHarmonics(const std::vector<HarmonicSpec>& harmonics, const std::string& path,
                  double newtons_per_unit, ViolationCollector* v, Model* model) {
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const HarmonicSpec& h = harmonics[i];
    if (h.order == 1) continue;  // F_p, resolved by the caller
    const std::string field = path + "[" + std::to_string(i) + "]";
    bool ok = v->RequireIntInRange(field + ".order", h.order, 1, kMaxHarmonicOrder);
    ok &= v->RequireFinite(field + ".amplitude", h.amplitude);
    ok &= v->RequireFinite(field + ".phase_rad", h.phase_rad);
    for (std::size_t j = 0; j < i; ++j) {
      if (harmonics[j].order == h.order) {
        v->Add(field + ".order", std::to_string(h.order), "distinct from the other harmonics'");
        ok = false;
      }
    }
    if (ok) {
      model->harmonics.push_back({h.order, h.amplitude * newtons_per_unit,
                                  std::remainder(h.phase_rad, 2.0 * kPi)});
    }
  }
}

}  // namespace internal

double Model::Period() const { return 2.0 * kPi * forcing_cycles / omega_rad_s; }
double Model::BaseFrequency() const { return omega_rad_s / forcing_cycles; }
double Model::NaturalFrequency() const { return std::sqrt(stiffness_n_per_m / mass_kg); }
double Model::DampingRatio() const {
  return damping_n_s_per_m / (2.0 * std::sqrt(stiffness_n_per_m * mass_kg));
}
double Model::LoadRatio() const { return mean_force_n / force_amplitude_n; }
double Model::FrequencyRatio() const { return omega_rad_s / NaturalFrequency(); }
double Model::LinearAmplification() const {
  const double r = FrequencyRatio();
  const double zeta = DampingRatio();
  return 1.0 / std::hypot(1.0 - r * r, 2.0 * zeta * r);
}
double Model::Force(double t) const {
  double force = mean_force_n + force_amplitude_n * std::sin(omega_rad_s * t + phase_rad);
  const double base = BaseFrequency();
  for (const ForceHarmonic& h : harmonics) {
    force += h.amplitude_n * std::sin(h.order * base * t + h.phase_rad);
  }
  return force;
}
double Model::ForceRate(double t) const {
  double rate = force_amplitude_n * omega_rad_s * std::cos(omega_rad_s * t + phase_rad);
  for (const ForceHarmonic& h : harmonics) {
    const double w = h.order * BaseFrequency();
    rate += h.amplitude_n * w * std::cos(w * t + h.phase_rad);
  }
  return rate;
}
double Model::ForceCurvature(double t) const {
  double curvature =
      -force_amplitude_n * omega_rad_s * omega_rad_s * std::sin(omega_rad_s * t + phase_rad);
  for (const ForceHarmonic& h : harmonics) {
    const double w = h.order * BaseFrequency();
    curvature -= h.amplitude_n * w * w * std::sin(w * t + h.phase_rad);
  }
  return curvature;
}
int Model::HighestOrder() const {
  int highest = forcing_cycles;
  for (const ForceHarmonic& h : harmonics) highest = std::max(highest, h.order);
  return highest;
}
double Model::DampingIn(Region region) const {
  if (region != Region::kFreeFlight) return damping_n_s_per_m;
  if (free_flight_damping_n_s_per_m) return *free_flight_damping_n_s_per_m;
  return damping_law == DampingLaw::kNonlinear ? 0.0 : damping_n_s_per_m;
}
void ValidateModel(const Model& m) {
  ViolationCollector v;
  v.RequirePositive("resolved.mass_kg", m.mass_kg);
  v.RequirePositive("resolved.half_backlash_m", m.half_backlash_m);
  v.RequirePositive("resolved.stiffness_n_per_m", m.stiffness_n_per_m);
  v.RequireNonNegative("resolved.damping_n_s_per_m", m.damping_n_s_per_m);
  v.RequireFinite("resolved.mean_force_n", m.mean_force_n);
  v.RequirePositive("resolved.force_amplitude_n", m.force_amplitude_n);
  v.RequirePositive("resolved.omega_rad_s", m.omega_rad_s);
  v.RequireFinite("resolved.phase_rad", m.phase_rad);
  for (std::size_t i = 0; i < m.harmonics.size(); ++i) {
    const std::string field = "resolved.harmonics[" + std::to_string(i) + "]";
    const ForceHarmonic& h = m.harmonics[i];
    // Orders count multiples of the base frequency w / q, so the forcing's orders (up to
    // kMaxHarmonicOrder) and the transmission error's reach q and p times further.
    v.RequireIntInRange(field + ".order", h.order, 1, kMaxBaseOrder);
    v.RequireFinite(field + ".amplitude_n", h.amplitude_n);
    v.RequireFinite(field + ".phase_rad", h.phase_rad);
    for (std::size_t j = 0; j < i; ++j) {
      if (m.harmonics[j].order == h.order) {
        v.Add(field + ".order", std::to_string(h.order), "distinct from the other harmonics'");
      }
    }
  }
  if (m.free_flight_damping_n_s_per_m) {
    v.RequireNonNegative("resolved.free_flight_damping_n_s_per_m", *m.free_flight_damping_n_s_per_m);
  }
  v.RequireIntInRange("resolved.forcing_cycles", m.forcing_cycles, 1, kMaxForcingCycles);
  if (m.mesh) {
    const MeshStiffnessWave& w = *m.mesh;
    v.RequireIntInRange("resolved.mesh.mesh_cycles", w.mesh_cycles, 1, kMaxMeshCycles);
    v.RequirePositive("resolved.mesh.single_pair_n_per_m", w.single_pair_n_per_m);
    v.RequirePositive("resolved.mesh.double_pair_n_per_m", w.double_pair_n_per_m);
    if (!(w.contact_ratio > 1.0 && w.contact_ratio < 2.0)) {
      v.Add("resolved.mesh.contact_ratio", FormatDouble(w.contact_ratio), "in (1, 2)");
    }
    v.RequireFinite("resolved.mesh.mesh_phase_rad", w.mesh_phase_rad);
    v.RequireFinite("resolved.mesh.driven_side_phase_rad", w.driven_side_phase_rad);
    v.RequireIntInRange("resolved.mesh.fourier_terms", w.fourier_terms, 0, kMaxFourierTerms);
    // The damping and w_n refer to the mean: a direct caller must have set it.
    if (v.empty() && !(std::abs(m.stiffness_n_per_m - w.MeanStiffness()) <=
                       1e-12 * w.MeanStiffness())) {
      v.Add("resolved.stiffness_n_per_m", FormatDouble(m.stiffness_n_per_m),
            "the wave's mean k_mean = " + FormatDouble(w.MeanStiffness()));
    }
  }
  if (!v.empty()) v.ThrowIfAny();

  // Strictly underdamped, with a margin for the rounding of c = 2 zeta sqrt(k m): at
  // critical damping the contact solution changes form (w_d = 0).
  const double zeta = m.DampingRatio();
  if (!(zeta < 1.0 - kCriticalDampingMargin)) {
    v.Add("resolved.damping_n_s_per_m", FormatDouble(m.damping_n_s_per_m),
          "below critical damping 2 sqrt(k m) = " +
              FormatDouble(2.0 * std::sqrt(m.stiffness_n_per_m * m.mass_kg)) +
              " (damping ratio below 1 - 1e-12)");
  }
  const double r = m.FrequencyRatio();
  if (!(r >= kMinFrequencyRatio && r <= kMaxFrequencyRatio)) {
    const double wn = m.NaturalFrequency();
    v.Add("resolved.omega_rad_s", FormatDouble(m.omega_rad_s),
          "in [" + FormatDouble(kMinFrequencyRatio * wn) + ", " +
              FormatDouble(kMaxFrequencyRatio * wn) + "] rad/s (1e-6 to 1e3 times w_n)");
  }
  // Undamped and exactly at resonance the contact response has no periodic particular
  // solution; the closed forms (and the physics) need some damping there.
  if (zeta == 0.0 && std::abs(r - 1.0) < 1e-9) {
    v.Add("resolved.omega_rad_s", FormatDouble(m.omega_rad_s),
          "away from the natural frequency when the damping ratio is 0");
  }
  v.ThrowIfAny();
}

ResolvedModel ResolveModel(const GearPairSpec& gear_pair, const LoadingSpec& loading,
                           DampingLaw damping_law) {
  ViolationCollector v;
  CheckGearPair(gear_pair, &v);
  if (!loading.loose_gear) v.RequirePositive("model.loading.frequency_hz", loading.frequency_hz);
  v.RequireFinite("model.loading.phase_rad", loading.phase_rad);
  if (gear_pair.free_flight_damping_n_s_per_m) {
    v.RequireNonNegative("model.gear_pair.free_flight_damping_n_s_per_m",
                         *gear_pair.free_flight_damping_n_s_per_m);
  }
  if (!v.empty()) v.ThrowIfAny();

  ResolvedModel resolved;
  resolved.pinion_base_radius_m =
      BaseRadius(gear_pair.module_mm, gear_pair.pinion_teeth, gear_pair.pressure_angle_deg);
  resolved.gear_base_radius_m =
      BaseRadius(gear_pair.module_mm, gear_pair.gear_teeth, gear_pair.pressure_angle_deg);
  const double rp = resolved.pinion_base_radius_m;
  const double rg = resolved.gear_base_radius_m;
  const double ip = gear_pair.pinion_inertia_kg_m2;
  const double ig = gear_pair.gear_inertia_kg_m2;

  Model& m = resolved.model;
  m.half_backlash_m = gear_pair.half_backlash_m;
  m.stiffness_n_per_m = gear_pair.mesh_stiffness_n_per_m;
  m.damping_law = damping_law;
  if (gear_pair.mesh_cycle && loading.loose_gear) {
    v.Add("model.gear_pair.mesh_cycle", "given",
          "unset with a loose gear (a varying mesh stiffness is not combined with the "
          "loose-gear form yet)");
    v.ThrowIfAny();
  }
  internal::ResolveMeshStiffness(gear_pair, &v, &m);
  if (!v.empty()) v.ThrowIfAny();
  if (loading.loose_gear) {
    internal::ResolveLooseGear(gear_pair, *loading.loose_gear, rp, rg, &v, &m);
  } else {
    m.mass_kg = ip * ig / (ig * rp * rp + ip * rg * rg);
    m.damping_n_s_per_m =
        2.0 * gear_pair.damping_ratio * std::sqrt(m.stiffness_n_per_m * m.mass_kg);
    m.omega_rad_s = 2.0 * kPi * loading.frequency_hz;
    // Reduced to (-pi, pi]: w t + phi_0 with a huge phi_0 would lose the forcing's phase
    // to rounding (phi_0 = 1e16 changed the answer). Equivalent phases share a cache key.
    m.phase_rad = std::remainder(loading.phase_rad, 2.0 * kPi);
    if (ResolvesAmplitudeFromHarmonic(loading, &v, &m)) {
      if (loading.torques) {
        v.Add("model.loading.torques", "given",
              "unset when a harmonic of order 1 gives F_p (the torques fix it)");
      } else if (v.RequireFinite("model.loading.forces.mean_force_n", loading.mean_force_n)) {
        m.mean_force_n = loading.mean_force_n;
      }
    } else {
      ResolveForces(loading, ip, ig, rp, rg, &v, &m);
    }
    internal::AddHarmonics(loading.harmonics, "model.loading.harmonics", 1.0, &v, &m);
    internal::ResolveMeshTiming(gear_pair, loading.frequency_hz, &v, &m);
  }
  if (gear_pair.free_flight_damping_n_s_per_m) {
    m.free_flight_damping_n_s_per_m = gear_pair.free_flight_damping_n_s_per_m;
  }
  v.ThrowIfAny();

  // Range checks that need the derived values, reported against the inputs they come
  // from, with the derived quantity named beside.
  try {
    ValidateModel(m);
  } catch (const InvalidInputError& error) {
    std::vector<FieldViolation> attributed = error.violations();
    for (FieldViolation& f : attributed) {
      f.derived = f.field;
      if (f.field == "resolved.omega_rad_s") {
        f.field = "model.loading.frequency_hz";
        f.derived = "w = 2 pi frequency_hz";
      } else if (f.field == "resolved.damping_n_s_per_m") {
        f.field = "model.gear_pair.damping_ratio";
        f.derived = "c_m = 2 zeta sqrt(k_m m_e)";
      } else {
        f.field = "model.gear_pair";
      }
    }
    throw InvalidInputError(std::move(attributed));
  }
  return resolved;
}

}  // namespace gearrattle::core

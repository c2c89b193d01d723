#include "mesh_cycle.h"

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <utility>

namespace gearrattle::core::internal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::string_view kPath = "model.gear_pair.mesh_cycle.";

// The ratio f_m / f is taken as p / q when it agrees to this (relative); the model then
// uses exactly p / q f.
constexpr double kRatioTolerance = 1e-9;
constexpr int kMaxErrorOrder = 8;

std::string Field(std::string_view name) { return std::string(kPath) + std::string(name); }

// The best rational approximation p / q of x > 0 with q <= max_q (continued fraction),
// or {0, 0} when none is within the tolerance.
std::pair<long long, long long> RecogniseRatio(double x, long long max_q, long long max_p) {
  long long p0 = 0, q0 = 1, p1 = 1, q1 = 0;
  double rest = x;
  for (int i = 0; i < 64; ++i) {
    const double whole = std::floor(rest);
    if (whole > 1e12) break;
    const auto a = static_cast<long long>(whole);
    const long long p2 = a * p1 + p0, q2 = a * q1 + q0;
    if (q2 > max_q || p2 > max_p) break;
    if (std::abs(static_cast<double>(p2) / static_cast<double>(q2) - x) <= kRatioTolerance * x) {
      return {p2, q2};
    }
    p0 = p1; q0 = q1; p1 = p2; q1 = q2;
    const double fraction = rest - whole;
    if (fraction <= 0.0) break;
    rest = 1.0 / fraction;
  }
  return {0, 0};
}

}  // namespace

double ContactRatioFromGeometry(const GearPairSpec& g, const MeshCycleSpec& mesh,
                                ViolationCollector* v) {
  const double module = g.module_mm * 1e-3;
  const double alpha = g.pressure_angle_deg * kPi / 180.0;
  const double r1 = module * g.pinion_teeth / 2.0, r2 = module * g.gear_teeth / 2.0;
  const double rb1 = r1 * std::cos(alpha), rb2 = r2 * std::cos(alpha);
  const double addendum = mesh.addendum_coefficient * module;
  const double standard = r1 + r2;
  const double centre = mesh.centre_distance_mm ? *mesh.centre_distance_mm * 1e-3 : standard;
  // The working pressure angle: a cos(alpha_w) = a_0 cos(alpha), the base circles fixed.
  const double cos_working = standard * std::cos(alpha) / centre;
  if (!(cos_working <= 1.0)) {
    v->AddDerived(Field("centre_distance_mm"), "a cos(alpha_w) = a_0 cos(alpha)",
                  FormatDouble(centre * 1e3),
                  "at least the sum of the base radii, " + FormatDouble((rb1 + rb2) * 1e3) + " mm");
    return 0.0;
  }
  const double sin_working = std::sqrt(1.0 - cos_working * cos_working);
  const double ra1 = r1 + addendum, ra2 = r2 + addendum;
  // Path of contact over the base pitch pi m cos(alpha).
  const double path = std::sqrt(ra1 * ra1 - rb1 * rb1) + std::sqrt(ra2 * ra2 - rb2 * rb2) -
                      centre * sin_working;
  return path / (kPi * module * std::cos(alpha));
}

void ResolveMeshStiffness(const GearPairSpec& g, ViolationCollector* v, Model* m) {
  if (!g.mesh_cycle) return;
  const MeshCycleSpec& mesh = *g.mesh_cycle;
  bool ok = v->RequirePositive(Field("mesh_frequency_hz"), mesh.mesh_frequency_hz);
  ok &= v->RequireFinite(Field("mesh_phase_rad"), mesh.mesh_phase_rad);
  ok &= v->RequireFinite(Field("driven_side_phase_rad"), mesh.driven_side_phase_rad);
  ok &= v->RequireIntInRange(Field("fourier_terms"), mesh.fourier_terms, 0, kMaxFourierTerms);
  const double k1 = mesh.single_tooth_stiffness_n_per_m.value_or(g.mesh_stiffness_n_per_m);
  const double k2 = mesh.double_tooth_stiffness_n_per_m.value_or(g.mesh_stiffness_n_per_m);
  ok &= v->RequirePositive(Field("single_tooth_stiffness_n_per_m"), k1);
  ok &= v->RequirePositive(Field("double_tooth_stiffness_n_per_m"), k2);
  double epsilon = 0.0;
  if (mesh.contact_ratio) {
    epsilon = *mesh.contact_ratio;
    if (!(std::isfinite(epsilon) && epsilon > 1.0 && epsilon < 2.0)) {
      v->Add(Field("contact_ratio"), FormatDouble(epsilon), "in (1, 2)");
      ok = false;
    }
  } else {
    ok &= v->RequireInRange(Field("addendum_coefficient"), mesh.addendum_coefficient, 0.0, 2.0, true) &&
          mesh.addendum_coefficient > 0.0;
    if (mesh.centre_distance_mm) ok &= v->RequirePositive(Field("centre_distance_mm"), *mesh.centre_distance_mm);
    if (ok) {
      epsilon = ContactRatioFromGeometry(g, mesh, v);
      if (epsilon != 0.0 && !(epsilon > 1.0 && epsilon < 2.0)) {
        v->AddDerived(Field("contact_ratio"), "epsilon from the geometry", FormatDouble(epsilon),
                      "in (1, 2): give contact_ratio, or a geometry with one or two pairs in mesh");
        ok = false;
      }
      ok &= epsilon != 0.0;
    }
  }
  if (!ok || k1 == k2) {
    if (ok) m->stiffness_n_per_m = k1;  // K1 = K2: the constant-stiffness model itself
    return;
  }
  MeshStiffnessWave wave;
  wave.single_pair_n_per_m = k1;
  wave.double_pair_n_per_m = k2;
  wave.contact_ratio = epsilon;
  wave.mesh_phase_rad = std::remainder(mesh.mesh_phase_rad, 2.0 * kPi);
  wave.driven_side_phase_rad = std::remainder(mesh.driven_side_phase_rad, 2.0 * kPi);
  wave.fourier_terms = mesh.fourier_terms;
  m->stiffness_n_per_m = wave.MeanStiffness();
  m->mesh = wave;
}

void ResolveMeshTiming(const GearPairSpec& g, double forcing_hz, ViolationCollector* v,
                       Model* m) {
  if (!g.mesh_cycle || !v->empty()) return;
  const MeshCycleSpec& mesh = *g.mesh_cycle;
  const auto& errors = mesh.transmission_error_harmonics;
  bool ok = true;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const std::string field = Field("transmission_error_harmonics[" + std::to_string(i) + "]");
    ok &= v->RequireIntInRange(field + ".order", errors[i].order, 1, kMaxErrorOrder);
    ok &= v->RequireFinite(field + ".amplitude", errors[i].amplitude);
    ok &= v->RequireFinite(field + ".phase_rad", errors[i].phase_rad);
    for (std::size_t j = 0; j < i; ++j) {
      if (errors[j].order == errors[i].order) {
        v->Add(field + ".order", std::to_string(errors[i].order), "distinct from the other harmonics'");
        ok = false;
      }
    }
  }
  // Nothing varies at the mesh frequency: the constant model, whatever f_m is.
  if (!ok || (!m->mesh && errors.empty())) return;

  const double ratio = mesh.mesh_frequency_hz / forcing_hz;
  const auto [p, q] = RecogniseRatio(ratio, kMaxForcingCycles, kMaxMeshCycles);
  if (q == 0) {
    v->AddDerived(Field("mesh_frequency_hz"), "f_m / f", FormatDouble(ratio),
                  "a ratio p / q of integers with q <= " + std::to_string(kMaxForcingCycles) +
                      " and p <= " + std::to_string(kMaxMeshCycles) + " (to 1e-9): mesh and " +
                      "forcing must share a period for a steady state; an incommensurate pair " +
                      "moves quasi-periodically and never repeats");
    return;
  }
  m->forcing_cycles = static_cast<int>(q);
  for (ForceHarmonic& h : m->harmonics) h.order *= static_cast<int>(q);
  if (m->mesh) m->mesh->mesh_cycles = static_cast<int>(p);
  // e(t) enters the relative displacement x - e as -m_e e''(t): for each harmonic the
  // force m_e (j w_m)^2 E_j sin(j w_m t + phi_j), merged with a forcing harmonic of the
  // same frequency.
  const double mesh_omega = 2.0 * kPi * forcing_hz * static_cast<double>(p) / static_cast<double>(q);
  for (const HarmonicSpec& e : errors) {
    const int order = e.order * static_cast<int>(p);
    const double w = e.order * mesh_omega;
    const double phase = std::remainder(e.phase_rad, 2.0 * kPi);
    const std::complex<double> added = m->mass_kg * w * w * e.amplitude *
                                       std::complex<double>(std::cos(phase), std::sin(phase));
    bool merged = false;
    for (ForceHarmonic& h : m->harmonics) {
      if (h.order != order) continue;
      const std::complex<double> sum =
          h.amplitude_n * std::complex<double>(std::cos(h.phase_rad), std::sin(h.phase_rad)) + added;
      h.amplitude_n = std::abs(sum);
      h.phase_rad = std::arg(sum);
      merged = true;
    }
    if (!merged) m->harmonics.push_back({order, std::abs(added), std::arg(added)});
  }
}

}  // namespace gearrattle::core::internal

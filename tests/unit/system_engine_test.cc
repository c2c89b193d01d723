// The system engines end to end (docs/systems.md, "Checks"): a gear pair written as a
// system (N = 1) gives the gear-pair engine's results; two uncoupled pairs as one N = 2
// system give each pair alone; the exact engine agrees with CVODE on impacting orbits of
// N = 2, 3 and 4; det(monodromy) = exp(-int trace(M^-1 C_R)); the multipliers equal
// those of the finite-difference Jacobian of the period map; input power equals
// dissipated power.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>
#include <string>
#include <vector>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/system.h"
#include "gearrattle/system_steady_state.h"
#include "system_propagator.h"
#include "system_test_models.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

struct PaperCase {
  DampingLaw law;
  double alpha;
};

// Strobe point, extrema, multipliers and powers of the six paper cases, from both engines.
// 1e-12 b: two exact solutions of the same motion, with switch times located to a few
// ulps by different searches, differ by rounding amplified along the orbit (the gear
// pair's contraction per period is strong at the defaults).
TEST(SystemEngine, AGearPairAsASystemGivesTheGearPairEnginesResults) {
  for (const PaperCase& c : {PaperCase{DampingLaw::kNonlinear, 0.5}, {DampingLaw::kNonlinear, 0.996},
                             {DampingLaw::kNonlinear, 2.0}, {DampingLaw::kLinear, 0.5},
                             {DampingLaw::kLinear, 0.996}, {DampingLaw::kLinear, 2.0}}) {
    SCOPED_TRACE(std::string(ToString(c.law)) + " alpha " + std::to_string(c.alpha));
    const Model model = testing::PaperModel(c.alpha, c.law);
    SteadyStateOptions options;
    options.keep_orbit_samples = false;
    const SteadyStateResult pair = SolveSteadyState(model, options);
    const SystemSteadyResult system = SolveSystemSteadyState(GearPairAsSystem(model), SystemSteadyOptions{});
    ASSERT_TRUE(pair.converged());
    ASSERT_TRUE(system.converged()) << system.message;
    ASSERT_EQ(system.multiplicity, pair.multiplicity);
    const double b = model.half_backlash_m;
    const std::vector<double>& strobe = system.strobe_states.back();
    EXPECT_NEAR(strobe[0], pair.poincare_points.back().x_m, 1e-12 * b);
    EXPECT_NEAR(strobe[1], pair.poincare_points.back().v_m_s, 1e-12 * b * model.NaturalFrequency());
    EXPECT_NEAR(system.coordinates[0].max, pair.metrics.x_max_m, 1e-12 * b);
    EXPECT_NEAR(system.coordinates[0].min, pair.metrics.x_min_m, 1e-12 * b);
    EXPECT_EQ(system.clearances[0].entries_upper, pair.metrics.entries_driving);
    EXPECT_EQ(system.clearances[0].entries_lower, pair.metrics.entries_driven);
    EXPECT_NEAR(system.clearances[0].contact_fraction_upper, pair.metrics.fraction_driving_contact, 1e-9);
    // Powers: 1e-12 of the work scale, for the reason above.
    const double scale = (std::abs(model.mean_force_n) + model.force_amplitude_n) *
                         (pair.metrics.x_max_m - pair.metrics.x_min_m) / pair.metrics.duration_s;
    EXPECT_NEAR(system.input_power_w, pair.metrics.input_power_w, 1e-12 * scale);
    EXPECT_NEAR(system.dissipated_power_w, pair.metrics.dissipated_power_w, 1e-12 * scale);
    ASSERT_EQ(system.floquet.multipliers.size(), 2u);
    EXPECT_NEAR(system.floquet.log_determinant, pair.floquet.log_determinant,
                1e-9 * std::abs(pair.floquet.log_determinant));
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(system.floquet.multipliers[i].log_modulus, pair.floquet.multipliers[i].log_modulus,
                  1e-7 * std::abs(pair.floquet.multipliers[i].log_modulus) + 1e-9);
    }
    std::printf("[ measured ] %-22s strobe dx %.1e b, dP_in %.1e of scale\n",
                (std::string(ToString(c.law)) + " " + std::to_string(c.alpha)).c_str(),
                std::abs(strobe[0] - pair.poincare_points.back().x_m) / b,
                std::abs(system.input_power_w - pair.metrics.input_power_w) / scale);
  }
}

// A chain of n masses between walls, a backlash between the first two and a stop on the
// last, damping proportional to stiffness, two harmonics and a mean force.
SystemModel Chain(int n, double w) {
  SystemModel s;
  for (int i = 0; i < n; ++i) s.coordinates.push_back("q" + std::to_string(i + 1));
  s.mass.assign(n, std::vector<double>(n, 0.0));
  s.stiffness = s.mass;
  s.damping = s.mass;
  for (int i = 0; i < n; ++i) s.mass[i][i] = 1.0 + 0.3 * i;
  auto spring = [&](int i, int j, double k) {
    s.stiffness[i][i] += k;
    if (j < 0) return;
    s.stiffness[j][j] += k;
    s.stiffness[i][j] -= k;
    s.stiffness[j][i] -= k;
  };
  spring(0, -1, 1.0);
  for (int i = 1; i < n; ++i) spring(i - 1, i, i == 1 ? 0.2 : 1.5);
  spring(n - 1, -1, 0.8);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) s.damping[i][j] = 0.05 * s.stiffness[i][j];
  }
  std::vector<double> gap(n, 0.0), last(n, 0.0);
  gap[0] = 1.0;
  gap[1] = -1.0;
  last[n - 1] = 1.0;
  s.clearances = {{"backlash", gap, 0.5, -0.5, 50.0, 0.5}, {"stop", last, 0.8, std::nullopt, 200.0, 0.1}};
  s.forcing.frequency_hz = w / (2.0 * M_PI);
  std::vector<double> amplitude(n, 0.0), phase(n, 0.0);
  amplitude[0] = 0.6;
  amplitude[n - 1] = 0.18;
  phase[n - 1] = 1.0;
  s.forcing.harmonics = {{1, amplitude, phase}, {2, std::vector<double>(n, 0.06), {}}};
  s.forcing.mean = std::vector<double>(n, 0.0);
  s.forcing.mean[0] = 0.05;
  return s;
}

struct SystemCase {
  std::string name;
  SystemModel model;
};

std::vector<SystemCase> ImpactingSystems() {
  return {{"NLvib 2-DOF, W = 0.65", Nlvib(0.65)},
          {"chain of 3, W = 0.6", Chain(3, 0.6)},
          {"chain of 4, W = 0.8", Chain(4, 0.8)}};
}

int Entries(const SystemSteadyResult& r) {
  int entries = 0;
  for (const ClearanceMetrics& c : r.clearances) entries += c.entries_upper + c.entries_lower;
  return entries;
}

// The work the forcing does in and out over the orbit, ~ |f| x (range of q) / D: the
// scale of the rounding of the power integrals (as in the gear pair's balance test).
double WorkScale(const SystemModel& m, const SystemSteadyResult& r) {
  double force = 0.0, range = 0.0;
  for (double f : m.forcing.mean) force += std::abs(f);
  for (const SystemHarmonic& h : m.forcing.harmonics) {
    for (double a : h.amplitude) force += std::abs(a);
  }
  for (const CoordinateMetrics& c : r.coordinates) range = std::max(range, c.max - c.min);
  return force * range / r.duration_s;
}

// The exact engine against CVODE on impacting periodic orbits of N = 2, 3 and 4. CVODE
// starts from the exact strobe state (the same attractor, found in a few periods) and
// runs at rtol 1e-12. 1e-7 of the length scale on the strobe state: CVODE's states are
// accurate to ~1e-9 of it at that tolerance, and a switch time it locates from its dense
// output to its own accuracy moves the state after it by as much times the gap's rate.
TEST(SystemEngine, TheExactEngineAgreesWithCvodeOnImpactingOrbits) {
  for (const SystemCase& c : ImpactingSystems()) {
    SCOPED_TRACE(c.name);
    SystemSteadyOptions with_rates;
    with_rates.rate_extrema = true;
    const SystemSteadyResult exact = SolveSystemSteadyState(c.model, with_rates);
    ASSERT_TRUE(exact.converged()) << exact.message;
    EXPECT_GT(Entries(exact), 0);
    SystemSteadyOptions options = with_rates;
    options.solver.kind = SolverKind::kCvode;
    options.solver.cvode.relative_tolerance = 1e-12;
    const int n = c.model.size();
    const std::vector<double>& z = exact.strobe_states.back();
    options.initial_q.assign(z.begin(), z.begin() + n);
    options.initial_v.assign(z.begin() + n, z.end());
    const SystemSteadyResult cvode = SolveSystemSteadyState(c.model, options);
    ASSERT_TRUE(cvode.converged()) << cvode.message;
    ASSERT_EQ(cvode.multiplicity, exact.multiplicity);
    const double length = SystemLengthScale(c.model);
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      worst = std::max(worst, std::abs(cvode.strobe_states.back()[i] - z[i]) / length);
      EXPECT_NEAR(cvode.coordinates[i].max, exact.coordinates[i].max, 1e-7 * length);
      EXPECT_NEAR(cvode.coordinates[i].rms, exact.coordinates[i].rms, 1e-7 * length);
      // Rates in the orbit's own rate scale (the largest |q'| extremum), for the reason the
      // states agree to 1e-7.
      const double rate = std::max(std::abs(exact.coordinates[i].velocity_max),
                                   std::abs(exact.coordinates[i].velocity_min));
      EXPECT_NEAR(cvode.coordinates[i].velocity_max, exact.coordinates[i].velocity_max, 1e-7 * rate);
      EXPECT_NEAR(cvode.coordinates[i].velocity_min, exact.coordinates[i].velocity_min, 1e-7 * rate);
    }
    EXPECT_LE(worst, 1e-7);
    for (std::size_t e = 0; e < exact.clearances.size(); ++e) {
      EXPECT_EQ(cvode.clearances[e].entries_upper, exact.clearances[e].entries_upper);
      EXPECT_EQ(cvode.clearances[e].entries_lower, exact.clearances[e].entries_lower);
    }
    const double scale = WorkScale(c.model, exact);
    EXPECT_NEAR(cvode.input_power_w, exact.input_power_w, 1e-6 * scale);
    ASSERT_EQ(cvode.floquet.multipliers.size(), exact.floquet.multipliers.size());
    EXPECT_NEAR(cvode.floquet.multipliers[0].log_modulus, exact.floquet.multipliers[0].log_modulus, 1e-5);
    std::printf("[ measured ] %-24s entries %d, CVODE - exact: strobe %.1e L, P_in %.1e of scale, "
                "ln|mu_1| %.1e, exact %.1f ms, CVODE %.1f ms\n", c.name.c_str(), Entries(exact),
                worst, std::abs(cvode.input_power_w - exact.input_power_w) / scale,
                cvode.floquet.multipliers[0].log_modulus - exact.floquet.multipliers[0].log_modulus,
                1e3 * exact.wall_time_s, 1e3 * cvode.wall_time_s);
  }
}

// Input power equals dissipated power on a periodic orbit: both are integrated
// separately over the same arcs (their own rounding, ~1e-15 of the work scale);
// 1e-11 of it allowed, as for the gear pair.
TEST(SystemEngine, InputPowerEqualsDissipatedPowerOnPeriodicOrbits) {
  for (const SystemCase& c : ImpactingSystems()) {
    SCOPED_TRACE(c.name);
    const SystemSteadyResult r = SolveSystemSteadyState(c.model, SystemSteadyOptions{});
    ASSERT_TRUE(r.converged());
    const double scale = WorkScale(c.model, r);
    EXPECT_NEAR(r.input_power_w, r.dissipated_power_w, 1e-11 * scale);
    double elements = 0.0;
    for (const ClearanceMetrics& m : r.clearances) elements += m.dissipated_power_w;
    EXPECT_LE(elements, r.dissipated_power_w * (1 + 1e-12));
    std::printf("[ measured ] %-24s |P_in - P_diss| %.1e of the work scale\n", c.name.c_str(),
                std::abs(r.input_power_w - r.dissipated_power_w) / scale);
  }
}

// Walks one orbit from the strobe state and integrates trace(M^-1 C_R) over its arcs.
class TraceIntegral final : public internal::SystemObserver {
 public:
  explicit TraceIntegral(const internal::SystemDynamics& d) : dynamics_(d) {}
  void OnArc(internal::RegionKey region, double t0, double t1, const Eigen::VectorXd&,
             const Eigen::VectorXd&) override {
    integral += dynamics_.Region(region).damping_trace() * (t1 - t0);
  }
  double integral = 0.0;

 private:
  const internal::SystemDynamics& dynamics_;
};

internal::SystemPhaseState StrobePhase(const internal::SystemDynamics& d, const std::vector<double>& z) {
  const int n = d.size();
  internal::SystemPhaseState phase;
  phase.q = Eigen::Map<const Eigen::VectorXd>(z.data(), n);
  phase.v = Eigen::Map<const Eigen::VectorXd>(z.data() + n, n);
  phase.region = d.RegionOf(phase.q, phase.v);
  return phase;
}

// det(monodromy) = exp(-int trace(M^-1 C_R) dt): det exp(A s) = e^(s tr A) on every arc and
// det S = 1 at every switch. 1e-9 relative: the product's determinant rounds to a few
// ulps per arc times the conditioning of the modes.
TEST(SystemEngine, TheMonodromysDeterminantIsTheExponentialOfTheDampingTraceIntegral) {
  for (const SystemCase& c : ImpactingSystems()) {
    SCOPED_TRACE(c.name);
    const SystemSteadyResult r = SolveSystemSteadyState(c.model, SystemSteadyOptions{});
    ASSERT_TRUE(r.converged());
    auto propagator = internal::MakeSystemExactPropagator(c.model);
    internal::SystemPhaseState phase = StrobePhase(propagator->dynamics(), r.strobe_states.front());
    TraceIntegral trace(propagator->dynamics());
    for (int p = 0; p < r.multiplicity; ++p) {
      ASSERT_EQ(propagator->Advance(p, 0.0, c.model.Period(), &phase, &trace, nullptr),
                RunOutcome::kCompleted);
    }
    EXPECT_NEAR(r.floquet.log_determinant, -trace.integral, 1e-9 * trace.integral);
  }
}

// The multipliers against the eigenvalues of the central-difference Jacobian of the
// k-period map (steps 1e-7 of the length scale and of its rate: the map is smooth away
// from grazing, the difference errs by ~(step)^2 times its curvature plus rounding /
// step, ~1e-8 of the multipliers).
TEST(SystemEngine, TheMultipliersAreThoseOfTheFiniteDifferenceJacobianOfThePeriodMap) {
  for (const SystemCase& c : ImpactingSystems()) {
    SCOPED_TRACE(c.name);
    const SystemSteadyResult r = SolveSystemSteadyState(c.model, SystemSteadyOptions{});
    ASSERT_TRUE(r.converged());
    ASSERT_FALSE(r.floquet.grazing);
    auto propagator = internal::MakeSystemExactPropagator(c.model);
    const internal::SystemDynamics& d = propagator->dynamics();
    const int n = d.size();
    const std::vector<double> z = r.strobe_states.back();
    auto map = [&](const std::vector<double>& start) {
      internal::SystemPhaseState phase = StrobePhase(d, start);
      for (int p = 0; p < r.multiplicity; ++p) {
        EXPECT_EQ(propagator->Advance(p, 0.0, c.model.Period(), &phase, nullptr, nullptr),
                  RunOutcome::kCompleted);
      }
      Eigen::VectorXd y(2 * n);
      y << phase.q, phase.v;
      return y;
    };
    const double length = SystemLengthScale(c.model);
    const double rate = 2.0 * M_PI * c.model.forcing.frequency_hz;
    Eigen::MatrixXd jacobian(2 * n, 2 * n);
    for (int j = 0; j < 2 * n; ++j) {
      const double h = 1e-7 * length * (j < n ? 1.0 : rate);
      std::vector<double> plus = z, minus = z;
      plus[j] += h;
      minus[j] -= h;
      jacobian.col(j) = (map(plus) - map(minus)) / (2 * h);
    }
    Eigen::VectorXd moduli = Eigen::EigenSolver<Eigen::MatrixXd>(jacobian).eigenvalues().cwiseAbs();
    std::sort(moduli.data(), moduli.data() + moduli.size(), std::greater<double>());
    for (int i = 0; i < 2 * n; ++i) {
      const double mu = std::exp(r.floquet.multipliers[i].log_modulus);
      EXPECT_NEAR(moduli(i), mu, 1e-5 * std::max(mu, 1e-3)) << "multiplier " << i;
    }
  }
}

// The rates' extrema of the paper's gear pair (as a system) against the gear-pair engine's
// own orbit: its 20,000 samples a period and its contact switches, where q'' jumps and a
// rate's extremum may sit (GSND's damping force sets in there). An extremum at a switch
// is that switch's rate, to the 1e-12 b w_n of two exact solutions (as above); this
// assumes the switch's rate is the extremum whenever it beats every sample, which holds
// in these cases (a true extremum just inside the next arc would fail the test, not pass it). One inside
// an arc is a sample's within 2 max|a| dt, max|a| over the sample and its neighbours (the
// extremum lies within dt of it, and q' moves by at most |a| dt over that; twice, for the
// acceleration between samples); no sample may exceed it.
struct SampledExtremum {
  double value = 0.0;
  double slack = 0.0;  // how far the true extremum may lie beyond it
};

SampledExtremum SampledRateExtremum(const SteadyStateResult& pair, double sign, double round_off) {
  const SampleBlock& orbit = pair.orbit;
  std::size_t best = 0;
  for (std::size_t i = 1; i < orbit.size(); ++i) {
    if (sign * orbit.v_m_s[i] > sign * orbit.v_m_s[best]) best = i;
  }
  SampledExtremum out{orbit.v_m_s[best], 0.0};
  for (const ContactEvent& e : pair.orbit_events) {
    if (sign * e.v_m_s > sign * out.value) out = {e.v_m_s, round_off};
  }
  if (out.slack > 0.0) return out;
  const std::size_t lo = best == 0 ? 0 : best - 1, hi = std::min(best + 1, orbit.size() - 1);
  double a = 0.0;
  for (std::size_t j = lo; j <= hi; ++j) a = std::max(a, std::abs(orbit.a_m_s2[j]));
  out.slack = 2.0 * a * (orbit.t_s[1] - orbit.t_s[0]);
  return out;
}

TEST(SystemEngine, TheRatesExtremaAreTheGearPairsSampledOrSwitchRates) {
  for (const PaperCase& c : {PaperCase{DampingLaw::kNonlinear, 0.5}, {DampingLaw::kNonlinear, 2.0},
                             {DampingLaw::kLinear, 2.0}}) {
    SCOPED_TRACE(std::string(ToString(c.law)) + " alpha " + std::to_string(c.alpha));
    const Model model = testing::PaperModel(c.alpha, c.law);
    SteadyStateOptions options;
    options.samples_per_period = 20000;
    const SteadyStateResult pair = SolveSteadyState(model, options);
    SystemSteadyOptions with_rates;
    with_rates.rate_extrema = true;
    const SystemSteadyResult system = SolveSystemSteadyState(GearPairAsSystem(model), with_rates);
    ASSERT_TRUE(pair.converged() && system.converged());
    const double round_off = 1e-12 * model.half_backlash_m * model.NaturalFrequency();
    const SampledExtremum top = SampledRateExtremum(pair, 1.0, round_off);
    const SampledExtremum bottom = SampledRateExtremum(pair, -1.0, round_off);
    const CoordinateMetrics& x = system.coordinates[0];
    EXPECT_GE(x.velocity_max, top.value - round_off);
    EXPECT_LE(x.velocity_max, top.value + top.slack);
    EXPECT_LE(x.velocity_min, bottom.value + round_off);
    EXPECT_GE(x.velocity_min, bottom.value - bottom.slack);
    const double range = top.value - bottom.value;
    std::printf("[ measured ] %s alpha %.3g: rate extrema beyond the pair's %.1e, %.1e of the range "
                "(allowed %.1e, %.1e)\n",
                std::string(ToString(c.law)).c_str(), c.alpha, (x.velocity_max - top.value) / range,
                (bottom.value - x.velocity_min) / range, top.slack / range, bottom.slack / range);
    EXPECT_LT(std::max(top.slack, bottom.slack), 1e-4 * range);  // the check has teeth
  }
}

// A linear limit: NLvib's oscillator with its stop moved out of reach moves as
// Q e^(i W t), Q = (K - W^2 M + i W C)^-1 F, so each rate swings between -+W |Q_i|.
// 1e-9 of that: the extremum is a root of q'' located to a few ulps of time, where q' is
// flat, so the value is good to round-off of the closed form's sums.
TEST(SystemEngine, ALinearOrbitsRatesSwingByTheFrequencyResponse) {
  const double w = 0.65;
  SystemModel s = Nlvib(w);
  s.clearances[0].upper = 1e3;
  SystemSteadyOptions with_rates;
  with_rates.rate_extrema = true;
  const SystemSteadyResult r = SolveSystemSteadyState(s, with_rates);
  ASSERT_TRUE(r.converged()) << r.message;
  Eigen::Matrix2cd dynamic;
  dynamic << std::complex<double>(1.0 - w * w, 0.03 * w), std::complex<double>(-1.0, -0.03 * w),
      std::complex<double>(-1.0, -0.03 * w), std::complex<double>(2.0 - w * w, 0.06 * w);
  const Eigen::Vector2cd q = dynamic.inverse() * Eigen::Vector2cd(0.0, std::polar(0.1, M_PI / 2));
  for (int i = 0; i < 2; ++i) {
    const double swing = w * std::abs(q(i));
    EXPECT_NEAR(r.coordinates[i].velocity_max, swing, 1e-9 * swing);
    EXPECT_NEAR(r.coordinates[i].velocity_min, -swing, 1e-9 * swing);
  }
}

// The rates' extrema cost a search on every arc, so they are found only when asked; asking
// changes nothing else, to the bit, in either engine (the search only observes).
TEST(SystemEngine, RateExtremaAreFoundOnlyWhenAskedAndChangeNothingElse) {
  for (const SolverKind kind : {SolverKind::kExact, SolverKind::kCvode}) {
    SystemSteadyOptions plain;
    plain.solver.kind = kind;
    SystemSteadyOptions with_rates = plain;
    with_rates.rate_extrema = true;
    const SystemSteadyResult a = SolveSystemSteadyState(Chain(3, 0.6), plain);
    const SystemSteadyResult b = SolveSystemSteadyState(Chain(3, 0.6), with_rates);
    ASSERT_TRUE(a.converged() && b.converged());
    EXPECT_EQ(a.strobe_states, b.strobe_states);
    EXPECT_EQ(a.input_power_w, b.input_power_w);
    for (std::size_t i = 0; i < a.coordinates.size(); ++i) {
      EXPECT_EQ(a.coordinates[i].max, b.coordinates[i].max);
      EXPECT_EQ(a.coordinates[i].rms, b.coordinates[i].rms);
      EXPECT_EQ(a.coordinates[i].velocity_max, 0.0);
      EXPECT_EQ(a.coordinates[i].velocity_min, 0.0);
      EXPECT_GT(b.coordinates[i].velocity_max, 0.0);
      EXPECT_LT(b.coordinates[i].velocity_min, 0.0);
    }
  }
}

// Two gear pairs that do not touch each other, as one N = 2 system: each coordinate's
// motion is that pair's alone (its own system of N = 1, and the gear-pair engine).
TEST(SystemEngine, TwoUncoupledPairsAsOneSystemAreEachPairAlone) {
  const Model a = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  const Model b = testing::PaperModel(0.996, DampingLaw::kLinear);
  SystemModel both;
  both.coordinates = {"xa", "xb"};
  both.mass = {{a.mass_kg, 0.0}, {0.0, b.mass_kg}};
  both.damping = {{0.0, 0.0}, {0.0, b.damping_n_s_per_m}};
  both.clearances = {{"a", {1.0, 0.0}, a.half_backlash_m, -a.half_backlash_m, a.stiffness_n_per_m, a.damping_n_s_per_m},
                     {"b", {0.0, 1.0}, b.half_backlash_m, -b.half_backlash_m, b.stiffness_n_per_m, 0.0}};
  both.forcing.frequency_hz = a.omega_rad_s / (2.0 * M_PI);
  both.forcing.mean = {a.mean_force_n, b.mean_force_n};
  both.forcing.harmonics = {{1, {a.force_amplitude_n, b.force_amplitude_n}, {a.phase_rad, b.phase_rad}}};
  const SystemSteadyResult joint = SolveSystemSteadyState(both, SystemSteadyOptions{});
  ASSERT_TRUE(joint.converged()) << joint.message;
  const Model* pairs[2] = {&a, &b};
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    const SystemSteadyResult alone = SolveSystemSteadyState(GearPairAsSystem(*pairs[i]), SystemSteadyOptions{});
    ASSERT_TRUE(alone.converged());
    const double bl = pairs[i]->half_backlash_m;
    // The joint orbit's arcs end at either pair's switches: other pieces, other rounding.
    EXPECT_NEAR(joint.strobe_states.back()[i], alone.strobe_states.back()[0], 1e-12 * bl);
    EXPECT_NEAR(joint.coordinates[i].max, alone.coordinates[0].max, 1e-12 * bl);
    EXPECT_NEAR(joint.coordinates[i].rms, alone.coordinates[0].rms, 1e-12 * bl);
    EXPECT_EQ(joint.clearances[i].entries_upper, alone.clearances[0].entries_upper);
    EXPECT_EQ(joint.clearances[i].entries_lower, alone.clearances[0].entries_lower);
  }
}

}  // namespace
}  // namespace gearrattle::core

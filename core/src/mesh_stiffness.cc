// The time-varying mesh stiffness: the rectangular wave, its Fourier series and the
// schedule of its switches (mesh_schedule.h). docs/mesh-stiffness.md states the model.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "gearrattle/model.h"
#include "mesh_schedule.h"

namespace gearrattle::core {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double Fraction(double value) {
  const double f = value - std::floor(value);
  return f < 1.0 ? f : 0.0;  // floor rounding can leave exactly 1
}

// The phase of the wave on `side` at t = 0, as a cycle fraction.
double StartFraction(const MeshStiffnessWave& wave, int side) {
  const double phase = wave.mesh_phase_rad + (side < 0 ? wave.driven_side_phase_rad : 0.0);
  return Fraction(phase / kTwoPi);
}

}  // namespace

double MeshStiffnessWave::MeanStiffness() const {
  return (contact_ratio - 1.0) * double_pair_n_per_m + (2.0 - contact_ratio) * single_pair_n_per_m;
}

double Model::StiffnessIn(Region region, double tau) const {
  const int side = SideSign(region);
  if (side == 0) return 0.0;
  if (!mesh) return stiffness_n_per_m;
  const MeshStiffnessWave& w = *mesh;
  const double u = internal::MeshCycleFraction(*this, side, tau);
  const double d = w.contact_ratio - 1.0;  // the two-pair fraction of the cycle
  const double jump = w.double_pair_n_per_m - w.single_pair_n_per_m;
  if (w.fourier_terms == 0) return u < d ? w.double_pair_n_per_m : w.single_pair_n_per_m;
  // The indicator of [0, d) on the unit cycle: d + sum_n (sin 2 pi n u - sin 2 pi n (u - d))
  // / (pi n).
  double indicator = d;
  for (int n = 1; n <= w.fourier_terms; ++n) {
    indicator += (std::sin(kTwoPi * n * u) - std::sin(kTwoPi * n * (u - d))) /
                 (std::numbers::pi * n);
  }
  return w.single_pair_n_per_m + jump * indicator;
}

double Model::StiffnessRateIn(Region region, double tau) const {
  const int side = SideSign(region);
  if (side == 0 || !mesh || mesh->fourier_terms == 0) return 0.0;
  const MeshStiffnessWave& w = *mesh;
  const double u = internal::MeshCycleFraction(*this, side, tau);
  const double d = w.contact_ratio - 1.0;
  const double cycles_per_second = w.mesh_cycles / Period();
  double rate = 0.0;
  for (int n = 1; n <= w.fourier_terms; ++n) {
    rate += std::cos(kTwoPi * n * u) - std::cos(kTwoPi * n * (u - d));
  }
  return (w.double_pair_n_per_m - w.single_pair_n_per_m) * 2.0 * cycles_per_second * rate;
}

namespace internal {

double MeshCycleFraction(const Model& model, int side, double tau) {
  const MeshStiffnessWave& w = *model.mesh;
  return Fraction(StartFraction(w, side) + w.mesh_cycles * (tau / model.Period()));
}

MeshSchedule::MeshSchedule(const Model& model) {
  if (!model.mesh || model.mesh->fourier_terms != 0) return;
  const MeshStiffnessWave& w = *model.mesh;
  active_ = true;
  period_ = model.Period();
  const double cycle = period_ / w.mesh_cycles;
  const double d = w.contact_ratio - 1.0;
  for (int side : {+1, -1}) {
    const double u0 = StartFraction(w, side);
    std::vector<std::pair<double, double>> switches;
    // The cycle fraction reaches 0 (two pairs from then on) at (n - u0) T_m and d (one
    // pair) at (n + d - u0) T_m.
    for (int n = -1; n <= w.mesh_cycles + 1; ++n) {
      for (const auto& [fraction, level] :
           {std::pair{0.0, w.double_pair_n_per_m}, std::pair{d, w.single_pair_n_per_m}}) {
        const double t = (n + fraction - u0) * cycle;
        if (t >= 0.0 && t < period_) switches.emplace_back(t, level);
      }
    }
    std::sort(switches.begin(), switches.end());
    Side& s = sides_[side > 0 ? 0 : 1];
    for (const auto& [t, level] : switches) {
      s.times.push_back(t);
      s.after.push_back(level);
    }
  }
}

double MeshSchedule::LevelAt(int side, double tau) const {
  const Side& s = SideOf(side);
  auto next = std::upper_bound(s.times.begin(), s.times.end(), tau);
  // Before the period's first switch the level is the one the last switch set.
  if (next == s.times.begin()) return s.after.back();
  return s.after[static_cast<std::size_t>(next - s.times.begin()) - 1];
}

double MeshSchedule::NextSwitch(int side, double tau) const {
  const Side& s = SideOf(side);
  auto next = std::upper_bound(s.times.begin(), s.times.end(), tau);
  if (next != s.times.end()) return *next;
  // Past the last switch: the next period's first ones (tau may exceed T by rounding).
  for (double t : s.times) {
    if (t + period_ > tau) return t + period_;
  }
  return tau + period_;
}

std::vector<double> MeshSchedule::SwitchesIn(double tau_begin, double tau_end) const {
  std::vector<double> inside;
  for (const Side& s : sides_) {
    for (double t : s.times) {
      for (double shifted : {t, t + period_}) {
        if (shifted > tau_begin && shifted < tau_end) inside.push_back(shifted);
      }
    }
  }
  std::sort(inside.begin(), inside.end());
  inside.erase(std::unique(inside.begin(), inside.end()), inside.end());
  return inside;
}

}  // namespace internal
}  // namespace gearrattle::core

// Writes the data behind the paper's figures 4-14 as CSV files into a directory
// (default out/paper): one steady period of each of the six cases, and steady-state
// sweeps over alpha, F_m, k_m and zeta. scripts/plot_paper_figures.py draws them.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"

namespace {

using namespace gearrattle::core;

void WriteOrbit(const std::filesystem::path& dir, DampingLaw law, double alpha) {
  LoadingSpec loading;
  loading.load_ratio = alpha;
  const Model model = ResolveModel(GearPairSpec{}, loading, law).model;
  SteadyStateOptions options;
  options.samples_per_period = 20000;
  const SteadyStateResult r = SolveSteadyState(model, options);
  char name[64];
  std::snprintf(name, sizeof name, "orbit_%s_%g.csv", ToString(law).data(), alpha);
  std::ofstream out(dir / name);
  out << "t_s,x_m,v_m_s,a_m_s2,damping_force_n,stiffness_force_n,region\n";
  out.precision(17);
  for (std::size_t i = 0; i < r.orbit.size(); ++i) {
    out << r.orbit.t_s[i] << ',' << r.orbit.x_m[i] << ',' << r.orbit.v_m_s[i] << ','
        << r.orbit.a_m_s2[i] << ',' << r.orbit.damping_force_n[i] << ','
        << r.orbit.stiffness_force_n[i] << ',' << int{r.orbit.region[i]} << '\n';
  }
  std::snprintf(name, sizeof name, "envelope_%s_%g.csv", ToString(law).data(), alpha);
  std::ofstream env(dir / name);
  env << "quantity,t_s,value,is_maximum\n";
  env.precision(17);
  for (const Extremum& e : r.metrics.x_envelope) {
    env << "x_m," << e.t_s << ',' << e.value << ',' << e.is_maximum << '\n';
  }
  for (const Extremum& e : r.metrics.a_envelope) {
    env << "a_m_s2," << e.t_s << ',' << e.value << ',' << e.is_maximum << '\n';
  }
}

void WriteSweep(const std::filesystem::path& dir, const std::string& file, SweepParameter p,
                double from, double to, int steps) {
  std::ofstream out(dir / file);
  out << "damping," << ToString(p)
      << ",status,x_max_m,x_min_m,a_max_m_s2,a_min_m_s2,entries_driving,entries_driven,"
         "periods\n";
  out.precision(12);
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    SweepSpec spec;
    spec.damping_law = law;
    spec.inner = SweepAxis::Linear(p, from, to, steps);
    spec.steady.keep_orbit_samples = false;
    spec.steady.samples_per_period = 64;
    spec.threads = 2;
    for (const SweepPoint& point : RunSweep(spec).points) {
      const OrbitMetrics& m = point.result.metrics;
      out << ToString(law) << ',' << point.inner_value << ',' << ToString(m.status) << ','
          << m.x_max_m << ',' << m.x_min_m << ',' << m.a_max_m_s2 << ',' << m.a_min_m_s2 << ','
          << m.entries_driving << ',' << m.entries_driven << ','
          << point.result.periods_to_converge << '\n';
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    std::fprintf(stderr, "usage: gearrattle-reproduce [OUTPUT_DIR]   (default out/paper)\n");
    return 2;
  }
  const std::filesystem::path dir = argc > 1 ? argv[1] : "out/paper";
  std::filesystem::create_directories(dir);
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (double alpha : {0.5, 0.996, 2.0}) WriteOrbit(dir, law, alpha);
  }
  WriteSweep(dir, "sweep_load_ratio.csv", SweepParameter::kLoadRatio, 0.3, 1.2, 901);
  WriteSweep(dir, "sweep_mean_force.csv", SweepParameter::kMeanForce, 100.0, 2000.0, 96);
  WriteSweep(dir, "sweep_mesh_stiffness.csv", SweepParameter::kMeshStiffness, 2e7, 5e8, 97);
  WriteSweep(dir, "sweep_damping_ratio.csv", SweepParameter::kDampingRatio, 0.01, 0.2, 96);
  std::printf("wrote the paper's figure data to %s\n", dir.c_str());
  return 0;
}

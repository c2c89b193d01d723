// Helpers shared by the unit tests: models at the paper's defaults and the reference data.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gearrattle/model.h"
#include "test_data_dir.h"

namespace gearrattle::core::testing {

// The default gear pair (paper + our defaults) at a load ratio and frequency.
inline Model PaperModel(double load_ratio, DampingLaw law, double frequency_hz = 20.0,
                        double mean_force_n = 600.0) {
  LoadingSpec loading;
  loading.mean_force_n = mean_force_n;
  loading.load_ratio = load_ratio;
  loading.frequency_hz = frequency_hz;
  return ResolveModel(GearPairSpec{}, loading, law).model;
}

// A rectangular mesh stiffness wave (K1 0.8e8, K2 1.2e8 N/m, contact ratio 1.6) at the
// forcing frequency, 3 kHz, in impacting motion (GSND, alpha 0.5).
inline Model MeshWaveModel() {
  GearPairSpec gear;
  MeshCycleSpec mesh;
  mesh.mesh_frequency_hz = 3000.0;
  mesh.single_tooth_stiffness_n_per_m = 0.8e8;
  mesh.double_tooth_stiffness_n_per_m = 1.2e8;
  mesh.contact_ratio = 1.6;
  gear.mesh_cycle = mesh;
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 3000.0;
  return ResolveModel(gear, loading, DampingLaw::kNonlinear).model;
}

struct NamedModel {
  std::string name;
  Model model;
};

// Models that exercise every branch of the exact solver's arcs: the paper's six cases, at
// 50 Hz, with engine orders 2 and 3, and with a mesh stiffness wave. `alphas` replaces
// the paper's load ratios (0.5, 0.996, 2) at 20 Hz when given.
inline std::vector<NamedModel> ExactSolverModels(std::vector<double> alphas = {0.5, 0.996, 2.0}) {
  std::vector<NamedModel> cases;
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const std::string name(ToString(law));
    for (const double alpha : alphas) {
      cases.push_back({name + " alpha " + std::to_string(alpha), PaperModel(alpha, law)});
    }
    cases.push_back({name + " alpha 0.5 at 50 Hz", PaperModel(0.5, law, 50.0)});
    Model orders = PaperModel(0.5, law);
    orders.harmonics.push_back({2, 150.0, 0.4});
    orders.harmonics.push_back({3, 60.0, -1.1});
    cases.push_back({name + " alpha 0.5, orders 2 and 3", orders});
  }
  cases.push_back({"mesh stiffness wave, 3 kHz, alpha 0.5", MeshWaveModel()});
  return cases;
}

inline nlohmann::json LoadReference() {
  std::ifstream in(std::string(gearrattle::testing::TestDataDir()) + "/public_reference.json");
  return nlohmann::json::parse(in);
}

}  // namespace gearrattle::core::testing

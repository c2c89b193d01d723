// Helpers shared by the unit tests: models at the paper's defaults and the reference data.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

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

inline nlohmann::json LoadReference() {
  std::ifstream in(std::string(gearrattle::testing::TestDataDir()) + "/public_reference.json");
  return nlohmann::json::parse(in);
}

}  // namespace gearrattle::core::testing

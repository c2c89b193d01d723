// The six paper cases (alpha 0.5, 0.996, 2 under both damping laws) at the default gear
// pair and 20 Hz, shared by the benchmarks and the peer-comparison orbit dump.
#pragma once

#include <array>
#include <string>

#include "gearrattle/model.h"

namespace gearrattle::core::bench {

inline constexpr std::array<double, 3> kPaperAlphas = {0.5, 0.996, 2.0};
inline constexpr std::array<DampingLaw, 2> kPaperLaws = {DampingLaw::kNonlinear,
                                                         DampingLaw::kLinear};

inline Model PaperModel(DampingLaw law, double alpha) {
  LoadingSpec loading;
  loading.load_ratio = alpha;
  return ResolveModel(GearPairSpec{}, loading, law).model;
}

// "0.5", "0.996", "2": the names used in benchmark names and by bench/peers.
inline std::string AlphaName(double alpha) {
  return alpha == 0.5 ? "0.5" : alpha == 2.0 ? "2" : "0.996";
}

}  // namespace gearrattle::core::bench

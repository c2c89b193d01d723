// Prints the steady state of the paper's six cases (alpha 0.5, 0.996, 2 for both
// damping laws) at the default gear pair: a quick look at what core computes.
#include <cstdio>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"

int main() {
  using namespace gearrattle::core;
  std::printf("%-9s %6s %-21s %7s %5s %13s %13s %12s %12s %5s %5s\n", "damping", "alpha",
              "status", "periods", "k", "x_max_m", "x_min_m", "a_max_m_s2", "a_min_m_s2",
              "in+", "in-");
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (double alpha : {0.5, 0.996, 2.0}) {
      LoadingSpec loading;
      loading.load_ratio = alpha;
      const Model model = ResolveModel(GearPairSpec{}, loading, law).model;
      SteadyStateOptions options;
      options.keep_orbit_samples = false;
      const SteadyStateResult r = SolveSteadyState(model, options);
      std::printf("%-9s %6.3f %-21s %7d %5d %13.6e %13.6e %12.5e %12.5e %5d %5d\n",
                  ToString(law).data(), alpha, ToString(r.metrics.status).data(),
                  r.periods_to_converge, r.multiplicity, r.metrics.x_max_m, r.metrics.x_min_m,
                  r.metrics.a_max_m_s2, r.metrics.a_min_m_s2, r.metrics.entries_driving,
                  r.metrics.entries_driven);
    }
  }
  return 0;
}

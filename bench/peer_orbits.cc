#include "peer_orbits.h"

#include <algorithm>
#include <cstdio>
#include <memory>

#include "gearrattle/steady_state.h"
#include "paper_cases.h"

namespace gearrattle::core::bench {

int WritePeerOrbits(const std::string& path, int samples_per_period) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(std::fopen(path.c_str(), "w"),
                                                      &std::fclose);
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    return 2;
  }
  std::fprintf(out.get(), "{\"samples_per_period\": %d, \"cases\": [", samples_per_period);
  const char* separator = "\n";
  for (DampingLaw law : kPaperLaws) {
    for (double alpha : kPaperAlphas) {
      const Model model = PaperModel(law, alpha);
      for (SolverKind solver : {SolverKind::kExact, SolverKind::kCvode}) {
        SteadyStateOptions options;
        options.solver.kind = solver;
        options.samples_per_period = samples_per_period;
        const SteadyStateResult r = SolveSteadyState(model, options);
        std::fprintf(out.get(),
                     "%s{\"damping\": \"%s\", \"alpha\": \"%s\", \"solver\": \"%s\", "
                     "\"status\": \"%s\", \"periods\": %d, \"multiplicity\": %d, "
                     "\"entries_driving\": %d, \"entries_driven\": %d, "
                     "\"half_backlash_m\": %.17g, \"period_s\": %.17g, \"x_m\": [",
                     separator, ToString(law).data(), AlphaName(alpha).c_str(),
                     ToString(solver).data(),
                     r.converged() ? ToString(r.metrics.status).data() : "not_converged",
                     r.periods_to_converge, r.multiplicity, r.metrics.entries_driving,
                     r.metrics.entries_driven, model.half_backlash_m, model.Period());
        // The first period only (k = 1 for all six cases), without the closing sample.
        const std::size_t count =
            std::min(r.orbit.x_m.size(), static_cast<std::size_t>(samples_per_period));
        for (std::size_t j = 0; j < count; ++j) {
          std::fprintf(out.get(), j == 0 ? "%.17g" : ", %.17g", r.orbit.x_m[j]);
        }
        std::fprintf(out.get(), "]}");
        separator = ",\n";
      }
    }
  }
  std::fprintf(out.get(), "\n]}\n");
  return std::ferror(out.get()) ? 2 : 0;
}

}  // namespace gearrattle::core::bench

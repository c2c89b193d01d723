// Internal: the k-period stroboscopic map z -> P^k(z) of a model (from t = 0, where the
// forcing phase is phi_0) and its exact Jacobian, the monodromy of the k periods walked.
// Shooting, continuation and the Lyapunov exponents are written on it.
#pragma once

#include <memory>
#include <string>

#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/solver_options.h"
#include "matrix2.h"
#include "propagator.h"

namespace gearrattle::core::internal {

class StroboscopicMap {
 public:
  StroboscopicMap(const Model& model, const SolverOptions& solver);

  struct Image {
    State state;
    Region region = Region::kFreeFlight;
    ScaledMatrix2 jacobian;  // identity unless asked for
  };
  // k periods from z; the Jacobian when `with_jacobian`. Anything but kCompleted leaves
  // *image undefined and failure() says why.
  RunOutcome Apply(const State& z, int k, bool with_jacobian, Image* image,
                   const CancellationToken* cancel);

  const Model& model() const { return model_; }
  std::string failure() const { return failure_; }
  Propagator* propagator() { return propagator_.get(); }

 private:
  Model model_;
  std::unique_ptr<Propagator> propagator_;
  std::string failure_;
};

}  // namespace gearrattle::core::internal

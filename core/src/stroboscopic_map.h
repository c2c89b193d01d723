// Internal: the k-period stroboscopic map z -> P^k(z) of a model (from t = 0, where the
// forcing phase is phi_0) and its exact Jacobian, the monodromy of the k periods walked.
// Shooting, continuation and the Lyapunov exponents are written on it.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/solver_options.h"
#include "matrix2.h"
#include "propagator.h"

namespace gearrattle::core::internal {

class StroboscopicMap {
 public:
  using State = core::State;
  using Jacobian = ScaledMatrix2;
  // Shooting (shooting.h) measures residuals in units of b (x) and b w_n (v).
  static constexpr const char* kUnit = "b";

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

  // The kernels of shooting: z - (M - I)^-1 (P(z) - z) by Cramer's rule on the scaled
  // monodromy (M = e^L m), nothing when M - I is singular; the scaled norm; z + lambda s.
  std::optional<State> NewtonStep(const ScaledMatrix2& jacobian, const State& residual) const;
  double Norm(const State& d) const {
    return std::max(std::abs(d.x_m) / b_, std::abs(d.v_m_s) / (b_ * wn_));
  }
  static State Difference(const State& a, const State& b) {
    return {a.x_m - b.x_m, a.v_m_s - b.v_m_s};
  }
  static State Moved(const State& z, double lambda, const State& step) {
    return {z.x_m + lambda * step.x_m, z.v_m_s + lambda * step.v_m_s};
  }

  const Model& model() const { return model_; }
  std::string failure() const { return failure_; }
  Propagator* propagator() { return propagator_.get(); }

 private:
  Model model_;
  double b_, wn_;  // the shooting norm's scales
  std::unique_ptr<Propagator> propagator_;
  std::string failure_;
};

}  // namespace gearrattle::core::internal

// Internal: the tangent dynamics of the flow. An observer that multiplies the arcs'
// state-transition matrices and the switches' saltation matrices as a propagator reports
// them (the monodromy of what was advanced), the closed-form transition of each kind of
// arc, and the eigenvalues of a 2x2 monodromy as Floquet multipliers.
#pragma once

#include "contact_motion.h"
#include "gearrattle/floquet.h"
#include "matrix2.h"
#include "propagator.h"

namespace gearrattle::core::internal {

// exp(A s) for A = [[0, 1], [-k/m, -c/m]] (contact), from the constants the contact
// solution already has: e^(-sigma s) [[cos + (sigma/w_d) sin, sin/w_d],
// [-(w_n^2/w_d) sin, cos - (sigma/w_d) sin]] at w_d s.
ScaledMatrix2 ContactTransition(const ContactConstants& contact, double s);

// exp(A s) for A = [[0, 1], [0, a]] (free flight with damping c_f, a = -c_f/m):
// [[1, s phi_1(a s)], [0, e^(a s)]]; for a = 0 (GSND) [[1, s], [0, 1]].
ScaledMatrix2 FreeFlightTransition(double decay_rate, double s);

// At a switch where only the damping changes (the spring force vanishes on the
// boundary on both sides): I + (f+ - f-) n^T / (n^T f-) = [[1, 0], [-(c+ - c-)/m, 1]],
// the same for every crossing velocity v != 0.
Matrix2 DampingSaltation(double damping_before, double damping_after, double mass);

// The multipliers and what they say; `grazing` from the orbit's metrics.
FloquetAnalysis AnalyzeMonodromy(const ScaledMatrix2& monodromy, bool grazing);

// Multiplies up what a propagator reports: M <- S M at a switch, M <- Phi M after an arc.
class TangentAccumulator : public PropagationObserver {
 public:
  bool WantsTangent() const override { return true; }
  void OnArcTransition(const ScaledMatrix2& transition) override {
    monodromy_.PreMultiply(transition);
  }
  void OnSaltation(const Matrix2& saltation) override {
    monodromy_.PreMultiply(ScaledMatrix2{saltation, 0.0});
  }

  const ScaledMatrix2& monodromy() const { return monodromy_; }
  void Reset() { monodromy_ = ScaledMatrix2{}; }

 private:
  ScaledMatrix2 monodromy_;
};

}  // namespace gearrattle::core::internal

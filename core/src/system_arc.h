// Internal: the motion of a system on one arc (one region, from a start state at tau0 of
// the period) in closed form, and what the switch search needs of it: any linear
// functional c^T q (a gap, a coordinate) with its derivatives at a point, and bounds on
// its higher derivatives over a piece of the arc (docs/systems.md).
//
// With the region's split q = Z a + W b and modes eta = V^-1 [b; b']:
//   eta_k(s) = e^(lambda_k s) eta_k(0) + sum_tau G_tau,k e^(mu_tau tau0) E(lambda_k, mu_tau, s),
//   E(lambda, mu, s) = int_0^s e^(lambda (s - u)) e^(mu u) du = s e^(lambda s) phi_1((mu - lambda) s),
//   a(s) = a(0) + a'(0) s + sum_tau R_tau e^(mu_tau tau0) s^2 phi_2(mu_tau s),
// G the region's modal forcing and R its free-direction forcing. E stays exact when
// mu = lambda (resonance, and the zero eigenvalue under a constant force: secular
// growth) and on short arcs.
#pragma once

#include <array>
#include <memory>
#include <Eigen/Dense>
#include <vector>

#include "system_dynamics.h"

namespace gearrattle::core::internal {

// Everything at one time s of the arc: the modal amplitudes and the free coordinates
// with their first three derivatives. Positions and velocities are kept as increments
// from the arc's start (delta_eta = eta(s) - eta(0), delta_a, delta_a_rate), so that the
// state is q(0) plus increments: exactly the start state at s = 0, and never the start
// state reconstructed through V V^-1 (which rounds to cond(V) ulps).
struct ArcPoint {
  double s = 0.0;
  Eigen::VectorXcd delta_eta;
  std::array<Eigen::VectorXcd, 4> eta;  // eta and its first three derivatives
  Eigen::VectorXd delta_a, delta_a_rate;
  std::array<Eigen::VectorXd, 4> a;     // a'' and a''' in [2] and [3] ([0] and [1] unused)
  Eigen::VectorXcd e_mu;                // e^(mu s) per forcing term
};

// c^T q on a region, with what its bounds need: its coefficients on the modes and the
// free directions and, per forcing term, the amplitude of its forced response. The same
// for every arc of the region.
struct ArcFunctionalShape {
  Eigen::VectorXd direction;       // c
  Eigen::RowVectorXcd modal;       // c^T W V_b
  Eigen::RowVectorXd modal_abs;    // |modal|, for the bounds
  Eigen::RowVectorXcd modal_rate;  // c^T W V_v (the rows of V for b')
  Eigen::RowVectorXd free;         // c^T Z
  std::vector<double> forced;  // |forced response amplitude| per term (non-resonant modes)
  std::vector<double> free_forced;  // |c^T Z R_tau| per term
};

// c^T q on one arc: its region's shape and its value and rate at the arc's start.
struct ArcFunctional {
  const ArcFunctionalShape* shape = nullptr;
  std::shared_ptr<const ArcFunctionalShape> owned;  // set when the arc made the shape
  double value0 = 0.0, rate0 = 0.0;  // c^T q(0), c^T q'(0)
};

// What the arcs of a region share and no arc changes, computed once per region (the
// exact propagator keeps one per region it visits; building it per arc, with its
// allocations and moduli, was a quarter of the engine's time): the rates and moduli the
// bounds use, the conjugate pairs, and the shapes of the elements' gaps and of the
// coordinates. |G_tk e^(mu tau0)| = |G_tk|: every forcing rate is imaginary or zero.
struct RegionArcConstants {
  RegionArcConstants(const SystemDynamics& dynamics, const RegionDecomposition& region);
  ArcFunctionalShape Shape(const Eigen::VectorXd& c) const;

  const RegionDecomposition& region;
  int n = 0, r = 0, m = 0;
  std::vector<Complexd> rates;
  // |lambda_k|, |mu_t|, |G_tk|, 1 / (mu_t - lambda_k) (0 where they are equal), whether
  // mode k is resonant with term t, and whether it grows secularly (lambda_k = 0, or
  // resonant with a term that drives it).
  Eigen::VectorXd lambda_abs;
  std::vector<double> rate_abs;
  std::vector<Eigen::VectorXd> modal_abs;
  std::vector<Eigen::VectorXcd> inverse_gap;
  std::vector<std::vector<bool>> resonant;
  std::vector<bool> secular;
  // Per mode, the earlier mode it is the conjugate of (-1: computed itself); per forcing
  // term, likewise.
  std::vector<int> conjugate_of, term_conjugate_of;
  std::vector<ArcFunctionalShape> elements, coordinates;
};

class SystemArc {
 public:
  // The region must be usable (RegionDecomposition::failure() empty). This form builds
  // the region's constants for the one arc.
  SystemArc(const SystemDynamics& dynamics, const RegionDecomposition& region, double tau0,
            const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);
  SystemArc(const RegionArcConstants& constants, double tau0, const Eigen::VectorXd& q0,
            const Eigen::VectorXd& v0) {
    Restart(constants, tau0, q0, v0);
  }
  SystemArc() = default;
  // A new arc in place, keeping this one's storage where the sizes match.
  void Restart(const RegionArcConstants& constants, double tau0, const Eigen::VectorXd& q0,
               const Eigen::VectorXd& v0);

  // The point at s, written into `p`: its vectors keep their storage when they already
  // have the arc's sizes, so that a caller reusing points allocates nothing (malloc and
  // free were a fifth of the engine's time with a fresh point per evaluation).
  void At(double s, ArcPoint* p) const;
  ArcPoint At(double s) const {
    ArcPoint p;
    At(s, &p);
    return p;
  }
  // q, v and q'' at a point.
  Eigen::VectorXd Displacement(const ArcPoint& p) const;
  // q and v at a point into vectors that keep their storage (the arc's end, every arc).
  void StateAt(const ArcPoint& p, Eigen::VectorXd* q, Eigen::VectorXd* v) const;
  Eigen::VectorXd Velocity(const ArcPoint& p) const;
  Eigen::VectorXd Acceleration(const ArcPoint& p) const;

  // c^T q on this arc: of a shape the region's constants hold (nothing is copied), or of
  // any c (its shape made here).
  ArcFunctional Functional(const ArcFunctionalShape& shape) const;
  ArcFunctional Functional(const Eigen::VectorXd& c) const;
  // The n-th derivative (0..3) of a functional at a point.
  double Value(const ArcFunctional& f, const ArcPoint& p, int n) const;
  // A bound on |d^n/ds^n f| over [p.s, p.s + h] (n = 2 to 6; 6 for the turning points of
  // a rate). Every mode has Re lambda <= 0 (the region is passive) and every forcing rate
  // is imaginary or zero, which the bounds use.
  double DerivativeBound(const ArcFunctional& f, const ArcPoint& p, int n, double h) const;

  // exp(A_R s) in (q, v) coordinates: the state-transition matrix of the arc up to s.
  Eigen::MatrixXd Transition(double s) const;

  double tau0() const { return tau0_; }
  const RegionDecomposition& region() const { return c_->region; }
  const RegionArcConstants& constants() const { return *c_; }

 private:
  const RegionArcConstants* c_ = nullptr;
  std::shared_ptr<const RegionArcConstants> owned_;
  void AtStart(ArcPoint* p) const;

  double tau0_ = 0.0;
  int n_ = 0, r_ = 0, m_ = 0;
  Eigen::VectorXcd eta0_;
  Eigen::VectorXd q0_, v0_, a0_, a0_rate_;
  // Per forcing term, G and R with the phase e^(mu tau0) of the arc's start.
  std::vector<Eigen::VectorXcd> modal_;
  std::vector<Eigen::VectorXcd> free_;
  // StateAt's products (an arc is used by one thread, as its propagator is).
  mutable Eigen::VectorXcd modal_scratch_;
  mutable Eigen::VectorXd real_scratch_;
};

}  // namespace gearrattle::core::internal

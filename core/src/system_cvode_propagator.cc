// The CVODE system engine: the general path and the independent check of the exact one
// (docs/systems.md). CVODE integrates [q; q'] (and, for the monodromy, the variational
// equations Phi' = J Phi) in the current region; after every step its dense output is
// searched for the first element that changes state (a gap crossing a stop: a sign
// change of w_e . q - stop over the step, or a gap that turns back inside the step, a
// grazing contact without a sign change at the step's ends: where the gap's rate changes
// sign, the gap at that turning point is checked), and the integration restarts there in
// the new region, as the gear pair's CVODE path does at its roots.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bracketed_root.h"
#include "cvode_integrator.h"
#include "propagator.h"
#include "gearrattle/system_steady_state.h"
#include "system_propagator.h"
#include "system_strobe.h"

namespace gearrattle::core::internal {
namespace {

constexpr int kMaxArcsWithoutProgress = 64;
constexpr double kNegligibleRemainder = 16.0 * std::numeric_limits<double>::epsilon();

// One region's constant matrices: M^-1 K_R, M^-1 C_R and M^-1 d_R.
struct RegionMatrices {
  Eigen::MatrixXd k, c;
  Eigen::VectorXd offset;
};

class SystemOde final : public OdeSystem {
 public:
  SystemOde(const SystemDynamics* dynamics, bool tangent)
      : dynamics_(dynamics), n_(dynamics->size()), tangent_(tangent) {}
  int size() const { return tangent_ ? 2 * n_ + 4 * n_ * n_ : 2 * n_; }
  void set_region(RegionKey key) {
    auto found = regions_.find(key);
    if (found == regions_.end()) {
      const Eigen::MatrixXd& mi = dynamics_->inverse_mass();
      found = regions_.emplace(key, RegionMatrices{mi * dynamics_->RegionStiffness(key),
                                                   mi * dynamics_->RegionDamping(key),
                                                   mi * dynamics_->RegionOffsetForce(key)}).first;
    }
    current_ = &found->second;
    key_ = key;
  }
  RegionKey region() const { return key_; }

  // q'' of a state (y: q then q') in the current region.
  Eigen::VectorXd Acceleration(double t, const double* y) const {
    const Eigen::Map<const Eigen::VectorXd> q(y, n_), v(y + n_, n_);
    return dynamics_->inverse_mass() * dynamics_->Force(t) + current_->offset - current_->k * q -
           current_->c * v;
  }

  void RightHandSide(double t, const double* y, double* y_dot) const override {
    Eigen::Map<Eigen::VectorXd>(y_dot, n_) = Eigen::Map<const Eigen::VectorXd>(y + n_, n_);
    Eigen::Map<Eigen::VectorXd>(y_dot + n_, n_) = Acceleration(t, y);
    if (!tangent_) return;
    const int d = 2 * n_;
    const Eigen::Map<const Eigen::MatrixXd> phi(y + d, d, d);
    Eigen::Map<Eigen::MatrixXd> phi_dot(y_dot + d, d, d);
    phi_dot.topRows(n_) = phi.bottomRows(n_);
    phi_dot.bottomRows(n_) = -current_->k * phi.topRows(n_) - current_->c * phi.bottomRows(n_);
  }

  bool RootFunctions(double t, const double* y, double* g, int count) const override {
    if (!std::isfinite(t)) return false;  // as the gear pair's: no loop on a lost bracket
    const Eigen::Map<const Eigen::VectorXd> q(y, n_);
    const std::vector<SystemElement>& elements = dynamics_->elements();
    for (std::ptrdiff_t e = 0; 2 * e + 1 < count; ++e) {
      const SystemElement& element = elements[static_cast<std::size_t>(e)];
      const double gap = element.direction.dot(q);
      g[2 * e] = element.has_upper() ? gap - element.upper : 1.0;
      g[2 * e + 1] = element.has_lower() ? gap - element.lower : 1.0;
    }
    return true;
  }

  void Jacobian(double /*t*/, const double* /*y*/, double* jacobian) const override {
    const int size = this->size();
    Eigen::Map<Eigen::MatrixXd> j(jacobian, size, size);
    j.setZero();
    const int d = 2 * n_;
    for (int block = 0; block < size; block += d) {
      j.block(block, block + n_, n_, n_) = Eigen::MatrixXd::Identity(n_, n_);
      j.block(block + n_, block, n_, n_) = -current_->k;
      j.block(block + n_, block + n_, n_, n_) = -current_->c;
    }
  }

 private:
  const SystemDynamics* dynamics_;
  const int n_;
  const bool tangent_;
  std::map<RegionKey, RegionMatrices> regions_;
  const RegionMatrices* current_ = nullptr;
  RegionKey key_ = 0;
};

// The watched function of element e leaving `state` towards `after`: phi = sign (g - stop).
struct Exit {
  int element;
  ElementState after;
  double sign, stop;
};

std::vector<Exit> ExitsOf(const SystemDynamics& dynamics, RegionKey key) {
  std::vector<Exit> exits;
  const std::vector<SystemElement>& elements = dynamics.elements();
  for (int e = 0; e < static_cast<int>(elements.size()); ++e) {
    const SystemElement& el = elements[e];
    switch (StateOf(key, e)) {
      case ElementState::kFree:
        if (el.has_upper()) exits.push_back({e, ElementState::kUpper, -1.0, el.upper});
        if (el.has_lower()) exits.push_back({e, ElementState::kLower, 1.0, el.lower});
        break;
      case ElementState::kUpper: exits.push_back({e, ElementState::kFree, 1.0, el.upper}); break;
      case ElementState::kLower: exits.push_back({e, ElementState::kFree, -1.0, el.lower}); break;
    }
  }
  return exits;
}

// The largest natural rate with every element in contact (sqrt of the largest eigenvalue
// of M^-1 K_all), or the forcing's highest rate if that is larger.
// The fastest rate of the motion: the natural one with every element in contact, or the
// forcing's highest harmonic.
double FastestRate(const SystemDynamics& dynamics) {
  return std::max(dynamics.highest_forcing_rate(), FastestNaturalRate(dynamics));
}

class SystemCvodePropagator final : public SystemPropagator {
 public:
  SystemCvodePropagator(const SystemModel& model, const CvodeOptions& options)
      : dynamics_(model), options_(options), n_(dynamics_.size()),
        odes_{SystemOde(&dynamics_, false), SystemOde(&dynamics_, true)},
        length_(SystemLengthScale(model)), fastest_rate_(FastestRate(dynamics_)) {
    statistics_.steps = 0;
    statistics_.rhs_evaluations = 0;
    statistics_.root_returns = 0;
  }

  RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                     SystemPhaseState* state, SystemObserver* observer,
                     const CancellationToken* cancel) override;
  const SolverStatistics& statistics() const override { return statistics_; }
  std::string failure_message() const override { return failure_; }
  const SystemDynamics& dynamics() const override { return dynamics_; }

 private:
  bool Use(bool tangent);
  std::vector<double> Tolerances(bool tangent) const;
  std::vector<double> RestartState(const SystemPhaseState& state) const;
  bool Interpolate(double tau, std::vector<double>* y) {
    y->resize(odes_[active_].size());
    return integrator_[active_]->Interpolate(tau, y->data());
  }
  double PhiAt(const Exit& x, const std::vector<double>& y) const {
    return x.sign * (dynamics_.elements()[x.element].direction.dot(Eigen::Map<const Eigen::VectorXd>(y.data(), n_)) - x.stop);
  }
  double PhiRate(const Exit& x, const std::vector<double>& y) const {
    return x.sign * dynamics_.elements()[x.element].direction.dot(Eigen::Map<const Eigen::VectorXd>(y.data() + n_, n_));
  }
  // The first exit in (tau0, tau1] of the last step, from its dense output; nullopt if none.
  std::optional<std::pair<double, int>> FirstExit(const std::vector<Exit>& exits, double tau0,
                                                  double tau1);
  bool DeliverStep(double time_origin, double tau0, double tau1, SystemObserver* observer);

  SystemDynamics dynamics_;
  CvodeOptions options_;
  const int n_;
  SystemOde odes_[2];
  std::unique_ptr<CvodeIntegrator> integrator_[2];
  int active_ = 0;
  double length_;
  double fastest_rate_;  // the largest natural rate with every element in contact, or w_max
  SolverStatistics statistics_;
  std::string failure_;
};

std::vector<double> SystemCvodePropagator::Tolerances(bool tangent) const {
  // The gear pair's 1e-15 m of b = 50 um, i.e. 2e-11 of the length scale, on q; times the
  // fastest rate on q'. Phi is out of the error test, as the gear pair's
  // (cvode_propagator.cc, AbsoluteTolerance: each element's equation is linear, so Phi
  // obeys the state's equation without its forcing).
  const double rate = fastest_rate_;
  const double x = options_.absolute_tolerance_m / 50e-6 * length_;
  std::vector<double> atol(2 * static_cast<std::size_t>(n_), x);
  for (int i = n_; i < 2 * n_; ++i) atol[i] = x * rate;
  if (tangent) {
    const std::size_t d = 2 * static_cast<std::size_t>(n_);
    atol.resize(d + d * d, std::numeric_limits<double>::infinity());
  }
  return atol;
}

bool SystemCvodePropagator::Use(bool tangent) {
  active_ = tangent ? 1 : 0;
  if (integrator_[active_] == nullptr) {
    integrator_[active_] = std::make_unique<CvodeIntegrator>(
        &odes_[active_], odes_[active_].size(), options_, Tolerances(tangent));
  }
  // No CVODE root functions: every step's dense output is searched for the elements'
  // exits (FirstExit), which also finds the grazing ones CVODE's root finder cannot, and
  // the integration restarts at each; a root function CVODE would see start at a few ulps
  // from zero after the snap to the stop and stop with "root found at and very near t".
  return integrator_[active_]->ready() && integrator_[active_]->UseRootCount(0);
}

std::vector<double> SystemCvodePropagator::RestartState(const SystemPhaseState& state) const {
  std::vector<double> y(state.q.data(), state.q.data() + n_);
  y.insert(y.end(), state.v.data(), state.v.data() + n_);
  if (active_ == 1) {
    const int d = 2 * n_;
    for (int column = 0; column < d; ++column) {
      for (int row = 0; row < d; ++row) y.push_back(row == column ? 1.0 : 0.0);
    }
  }
  return y;
}

std::optional<std::pair<double, int>> SystemCvodePropagator::FirstExit(
    const std::vector<Exit>& exits, double tau0, double tau1) {
  std::optional<std::pair<double, int>> first;
  std::vector<double> y0, y1;
  if (!Interpolate(tau0, &y0) || !Interpolate(tau1, &y1)) return first;
  for (int i = 0; i < static_cast<int>(exits.size()); ++i) {
    const Exit& x = exits[i];
    double lo = tau0, phi_lo = std::max(PhiAt(x, y0), 0.0);
    double hi = tau1, phi_hi = PhiAt(x, y1);
    if (!(phi_hi < 0.0)) {
      // No sign change at the ends: a gap that turned back inside the step?
      const double r0 = PhiRate(x, y0), r1 = PhiRate(x, y1);
      if (!(r0 < 0.0 && r1 > 0.0)) continue;
      auto rate_at = [&](double tau) {
        std::vector<double> y;
        Interpolate(tau, &y);
        return PhiRate(x, y);
      };
      const double turn = FindSignChange(rate_at, tau0, tau1, r0, r1, TimeTolerance(tau1));
      std::vector<double> yt;
      if (!Interpolate(turn, &yt) || !(PhiAt(x, yt) < 0.0)) continue;
      hi = turn;
      phi_hi = PhiAt(x, yt);
    }
    if (phi_lo == 0.0) phi_lo = std::numeric_limits<double>::min();
    auto phi_at = [&](double tau) {
      std::vector<double> y;
      Interpolate(tau, &y);
      return PhiAt(x, y);
    };
    const double s = FindSignChange(phi_at, lo, hi, phi_lo, phi_hi, TimeTolerance(hi));
    if (!first || s < first->first) first = std::pair(s, i);
  }
  return first;
}

bool SystemCvodePropagator::DeliverStep(double time_origin, double tau0, double tau1,
                                        SystemObserver* observer) {
  std::vector<double> y;
  for (;;) {
    const double t = observer->NextSampleTime();
    const double tau = t - time_origin;
    if (!(tau < tau1)) break;
    if (!Interpolate(std::max(tau, tau0), &y)) return false;
    const Eigen::Map<const Eigen::VectorXd> q(y.data(), n_), v(y.data() + n_, n_);
    std::vector<double> y_dot(y.size());
    odes_[active_].RightHandSide(std::max(tau, tau0), y.data(), y_dot.data());
    observer->OnSample(t, odes_[active_].region(), q, v,
                       Eigen::Map<const Eigen::VectorXd>(y_dot.data() + n_, n_));
  }
  if (observer->WantsQuadrature()) {
    bool ok = true;
    const double piece = 1.0 / (kQuadraturePiecesPerRadian * fastest_rate_);
    ForEachQuadratureNode(tau0, tau1, piece, [&](double tau, double weight) {
      if (!ok || !(ok = Interpolate(tau, &y))) return;
      observer->OnQuadratureNode(odes_[active_].region(), tau, weight,
                                 Eigen::Map<const Eigen::VectorXd>(y.data(), n_),
                                 Eigen::Map<const Eigen::VectorXd>(y.data() + n_, n_));
    });
    if (!ok) return false;
  }
  if (observer->WantsTurningPoints()) {
    std::vector<double> y0, y1;
    if (!Interpolate(tau0, &y0) || !Interpolate(tau1, &y1)) return false;
    const std::vector<SystemElement>& elements = dynamics_.elements();
    const int count = n_ + static_cast<int>(elements.size());
    for (int index = 0; index < count; ++index) {
      const Eigen::VectorXd c = index < n_ ? Eigen::VectorXd(Eigen::VectorXd::Unit(n_, index))
                                           : elements[index - n_].direction;
      auto rate = [&](const std::vector<double>& s) {
        return c.dot(Eigen::Map<const Eigen::VectorXd>(s.data() + n_, n_));
      };
      const double r0 = rate(y0), r1 = rate(y1);
      if (!(r0 * r1 < 0.0)) continue;
      const double tau = FindSignChange(
          [&](double t) {
            std::vector<double> s;
            Interpolate(t, &s);
            return rate(s);
          },
          tau0, tau1, r0, r1, TimeTolerance(tau1));
      std::vector<double> s;
      if (!Interpolate(tau, &s)) return false;
      observer->OnTurningPoint(time_origin + tau, index,
                               c.dot(Eigen::Map<const Eigen::VectorXd>(s.data(), n_)), r0 > 0.0);
    }
    // The rates' turning points, when wanted: sign changes of q_i'' over the step, the
    // acceleration taken from the equations at the dense output's state.
    if (!observer->WantsRateTurningPoints()) return true;
    const SystemOde& ode = odes_[active_];
    const Eigen::VectorXd a0 = ode.Acceleration(tau0, y0.data()), a1 = ode.Acceleration(tau1, y1.data());
    for (int i = 0; i < n_; ++i) {
      if (!(a0(i) * a1(i) < 0.0)) continue;
      std::vector<double> s;
      const double tau = FindSignChange(
          [&](double t) {
            Interpolate(t, &s);
            return ode.Acceleration(t, s.data())(i);
          },
          tau0, tau1, a0(i), a1(i), TimeTolerance(tau1));
      if (!Interpolate(tau, &s)) return false;
      observer->OnRateTurningPoint(time_origin + tau, i, s[static_cast<std::size_t>(n_) + static_cast<std::size_t>(i)]);
    }
  }
  return true;
}


RunOutcome SystemCvodePropagator::Advance(std::int64_t period_index, double tau_begin,
                                          double tau_end, SystemPhaseState* state,
                                          SystemObserver* observer,
                                          const CancellationToken* cancel) {
  const bool tangent = observer != nullptr && observer->WantsTangent();
  auto fail = [&](const std::string& what) {
    failure_ = what.empty() ? integrator_[active_]->failure() : what;
    return RunOutcome::kSolverFailure;
  };
  if (!Use(tangent)) return fail("");
  SystemOde& ode = odes_[active_];
  CvodeIntegrator& cvode = *integrator_[active_];
  const double time_origin = static_cast<double>(period_index) * dynamics_.period();
  ode.set_region(state->region);
  std::vector<Exit> exits = ExitsOf(dynamics_, state->region);
  std::vector<double> y = RestartState(*state);
  if (!cvode.Restart(tau_begin, tau_end, y.data())) return fail("");
  std::int64_t steps_at_start = 0, rhs = 0;
  if (!cvode.Counters(&steps_at_start, &rhs)) return fail("");
  double previous = tau_begin, arc_start = tau_begin;
  int arcs_without_progress = 0;
  const int d = 2 * n_;
  auto close_arc = [&](double tau, const std::vector<double>& at) {
    state->q = Eigen::Map<const Eigen::VectorXd>(at.data(), n_);
    state->v = Eigen::Map<const Eigen::VectorXd>(at.data() + n_, n_);
    ++statistics_.segments;
    if (observer == nullptr) return;
    observer->OnArc(ode.region(), time_origin + arc_start, time_origin + tau, state->q, state->v);
    if (tangent) observer->OnTransition(Eigen::Map<const Eigen::MatrixXd>(at.data() + d, d, d));
  };
  for (;;) {
    if (IsCancelled(cancel)) return RunOutcome::kCancelled;
    double reached = previous;
    std::vector<double> y_reached(ode.size());
    const CvodeIntegrator::StepResult result = cvode.Step(tau_end, &reached, y_reached.data());
    if (result == CvodeIntegrator::StepResult::kFailure) return fail("");
    std::int64_t steps = 0;
    if (!cvode.Counters(&steps, &rhs)) return fail("");
    if (steps - steps_at_start > options_.max_steps_per_period) {
      return fail("CVODE: more than " + std::to_string(options_.max_steps_per_period) +
                  " steps in one forcing period (max_steps_per_period)");
    }
    if (result == CvodeIntegrator::StepResult::kRoot) ++statistics_.root_returns;
    const std::optional<std::pair<double, int>> exit = FirstExit(exits, previous, reached);
    const double bound = exit ? exit->first : reached;
    if (observer != nullptr && !DeliverStep(time_origin, previous, bound, observer)) return fail("");
    if (!exit) {
      previous = reached;
      if (result != CvodeIntegrator::StepResult::kStopTime) continue;
      close_arc(tau_end, y_reached);
      break;
    }
    std::vector<double> at;
    if (!Interpolate(bound, &at)) return fail("");
    close_arc(bound, at);
    const Exit& x = exits[exit->second];
    const SystemElement& el = dynamics_.elements()[x.element];
    const Eigen::VectorXd shift = dynamics_.inverse_mass() * el.direction;
    state->q += (x.stop - el.direction.dot(state->q)) / el.direction.dot(shift) * shift;
    const ElementState before = StateOf(state->region, x.element);
    state->region = WithState(state->region, x.element, x.after);
    if (observer != nullptr) {
      if (tangent) observer->OnSaltation(SystemSaltation(dynamics_, x.element, before, x.after));
      observer->OnSwitch(time_origin + bound, x.element, before, x.after,
                         el.direction.dot(state->v));
    }
    ode.set_region(state->region);
    exits = ExitsOf(dynamics_, state->region);
    arcs_without_progress = bound > arc_start ? 0 : arcs_without_progress + 1;
    if (arcs_without_progress > kMaxArcsWithoutProgress) {
      return fail("element switching made no progress at t = " +
                  std::to_string(time_origin + bound) + " s");
    }
    arc_start = previous = bound;
    if (tau_end - bound <= kNegligibleRemainder * std::abs(tau_end)) break;
    y = RestartState(*state);
    if (!cvode.Restart(bound, tau_end, y.data())) return fail("");
  }
  std::int64_t total_steps = 0, total_rhs = 0;
  for (const auto& integrator : integrator_) {
    std::int64_t s = 0, r = 0;
    if (integrator != nullptr && integrator->Counters(&s, &r)) {
      total_steps += s;
      total_rhs += r;
    }
  }
  statistics_.steps = total_steps;
  statistics_.rhs_evaluations = total_rhs;
  return RunOutcome::kCompleted;
}

}  // namespace

std::unique_ptr<SystemPropagator> MakeSystemCvodePropagator(const SystemModel& model,
                                                            const CvodeOptions& options) {
  return std::make_unique<SystemCvodePropagator>(model, options);
}

}  // namespace gearrattle::core::internal

#include "system_arc.h"

#include <algorithm>
#include <cmath>

#include "phi_functions.h"

namespace gearrattle::core::internal {
namespace {

// phi_1(x) = (e^x - 1) / x inside the series radius, by Horner in real arithmetic (no
// NaN-recovery branch of complex multiplication) with as many terms as |x| needs: the
// first neglected term, |x|^K / (K + 1)!, is below 2^-56 of phi_1 (>= 0.43 for |x| < 2)
// at K = 11, 15, 18 and 23 for |x| up to 1/8, 1/2, 1 and 2. The 1-DOF engine keeps its
// fixed 30 terms (phi_functions.h), so that its results stay bit for bit.
Complexd Phi1Series(Complexd x) {
  const double r2 = std::norm(x);
  const int terms = r2 <= 1.0 / 64.0 ? 11 : r2 <= 0.25 ? 15 : r2 <= 1.0 ? 18 : 23;
  const double xr = x.real(), xi = x.imag();
  // sum_(j < terms) x^j / (j + 1)!, from its last coefficient down.
  double re = phi_detail::kInverseFactorial[terms], im = 0.0;
  for (int k = terms - 2; k >= 0; --k) {
    const double next_re = re * xr - im * xi + phi_detail::kInverseFactorial[k + 1];
    im = re * xi + im * xr;
    re = next_re;
  }
  return {re, im};
}

// int_0^s e^(lambda (s - u)) e^(mu u) du, given e^(lambda s), e^(mu s) and
// 1 / (mu - lambda) (any value where mu - lambda is too small to divide by: the series
// is taken there).
Complexd Convolution(Complexd lambda, Complexd mu, double s, Complexd e_lambda, Complexd e_mu,
                     Complexd inverse_gap) {
  const Complexd x = (mu - lambda) * s;
  // |x| < R, without the hypot of std::abs.
  if (std::norm(x) < phi_detail::kSeriesRadius * phi_detail::kSeriesRadius) {
    return s * e_lambda * Phi1Series(x);
  }
  return (e_mu - e_lambda) * inverse_gap;
}

// phi_1 and phi_2 of z = i theta given e^z: by the series inside its radius, else by
// the recurrence from the e^z at hand (EvaluatePhiAndExponentialImaginary would take
// e^z twice more there, in its phi_1 and in its own e^z).
void FreePhi(double theta, Complexd e_z, Complexd* phi1, Complexd* phi2) {
  if (std::abs(theta) < phi_detail::kSeriesRadius) {
    const PhiAndExponential<Complexd> phi = EvaluatePhiAndExponentialImaginary(theta);
    *phi1 = phi.phi1;
    *phi2 = phi.phi2;
    return;
  }
  // w / (i theta) = (Im w, -Re w) / theta.
  const double inverse = 1.0 / theta;
  *phi1 = Complexd(e_z.imag() * inverse, (1.0 - e_z.real()) * inverse);
  *phi2 = Complexd(phi1->imag() * inverse, (1.0 - phi1->real()) * inverse);
}

}  // namespace

RegionArcConstants::RegionArcConstants(const SystemDynamics& dynamics,
                                       const RegionDecomposition& region_)
    : region(region_), n(dynamics.size()), r(region_.free_directions()), m(region_.modes()) {
  const std::vector<ForcingTerm>& terms = dynamics.forcing();
  for (const ForcingTerm& term : terms) rates.push_back(term.rate);
  const Eigen::VectorXcd& lambda = region.eigenvalues();
  // Conjugate pairs: the state is real, so a mode whose eigenvalue and eigenvector are the
  // conjugates of an earlier one's (Eigen's solver returns them so, adjacent) moves as
  // that mode's conjugate, given that the forcing's terms come in conjugate pairs as well
  // (SystemDynamics writes each harmonic as e^(+i w t) and e^(-i w t)). Half the work.
  term_conjugate_of.assign(terms.size(), -1);
  bool forcing_paired = true;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    if (terms[t].rate.imag() == 0.0) continue;
    if (t > 0 && terms[t].rate == std::conj(terms[t - 1].rate) &&
        term_conjugate_of[t - 1] < 0 && terms[t - 1].rate.imag() != 0.0) {
      term_conjugate_of[t] = static_cast<int>(t - 1);
    } else if (t + 1 >= terms.size() || terms[t + 1].rate != std::conj(terms[t].rate)) {
      forcing_paired = false;
    }
  }
  conjugate_of.assign(static_cast<std::size_t>(m), -1);
  for (int k = 1; forcing_paired && k < m; ++k) {
    if (lambda(k).imag() != 0.0 && conjugate_of[static_cast<std::size_t>(k - 1)] < 0 &&
        lambda(k) == std::conj(lambda(k - 1)) &&
        region.V().col(k) == region.V().col(k - 1).conjugate()) {
      conjugate_of[static_cast<std::size_t>(k)] = k - 1;
    }
  }
  lambda_abs = lambda.cwiseAbs();
  secular.assign(static_cast<std::size_t>(m), false);
  for (int k = 0; k < m; ++k) secular[static_cast<std::size_t>(k)] = lambda(k) == 0.0;
  for (std::size_t t = 0; t < rates.size(); ++t) {
    const Complexd mu = rates[t];
    rate_abs.push_back(std::abs(mu));
    modal_abs.push_back(region.modal_forcing()[t].cwiseAbs());
    Eigen::VectorXcd inverse = Eigen::VectorXcd::Zero(m);
    std::vector<bool> with(static_cast<std::size_t>(m), false);
    for (int k = 0; k < m; ++k) {
      const Complexd gap = mu - lambda(k);
      if (gap != 0.0) inverse(k) = 1.0 / gap;
      with[static_cast<std::size_t>(k)] =
          lambda(k) == 0.0 || std::abs(mu - lambda(k)) < 1e-9 * (std::abs(mu) + std::abs(lambda(k)));
      if (with[static_cast<std::size_t>(k)] && region.modal_forcing()[t](k) != 0.0) {
        secular[static_cast<std::size_t>(k)] = true;
      }
    }
    inverse_gap.push_back(std::move(inverse));
    resonant.push_back(std::move(with));
  }
  for (const SystemElement& e : dynamics.elements()) elements.push_back(Shape(e.direction));
  for (int i = 0; i < n; ++i) coordinates.push_back(Shape(Eigen::VectorXd::Unit(n, i)));
}

ArcFunctionalShape RegionArcConstants::Shape(const Eigen::VectorXd& c) const {
  ArcFunctionalShape f;
  f.direction = c;
  const int nw = n - r;
  if (m > 0) {
    const Eigen::RowVectorXcd cw = (c.transpose() * region.W()).cast<Complexd>();
    f.modal = cw * region.V().topRows(nw);
    f.modal_abs = f.modal.cwiseAbs();
    f.modal_rate = cw * region.V().bottomRows(nw);
  }
  if (r > 0) f.free = c.transpose() * region.Z();
  const Eigen::VectorXcd& lambda = region.eigenvalues();
  for (std::size_t t = 0; t < rates.size(); ++t) {
    Complexd forced = 0.0;
    for (int k = 0; k < m; ++k) {
      if (resonant[t][static_cast<std::size_t>(k)]) continue;
      forced += f.modal(k) * region.modal_forcing()[t](k) / (rates[t] - lambda(k));
    }
    f.forced.push_back(std::abs(forced));
    f.free_forced.push_back(
        r > 0 ? std::abs((f.free.cast<Complexd>() * region.free_forcing()[t]).value()) : 0.0);
  }
  return f;
}

SystemArc::SystemArc(const SystemDynamics& dynamics, const RegionDecomposition& region,
                     double tau0, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0)
    : owned_(std::make_shared<RegionArcConstants>(dynamics, region)) {
  Restart(*owned_, tau0, q0, v0);
}

void SystemArc::Restart(const RegionArcConstants& constants, double tau0,
                        const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) {
  c_ = &constants;
  const RegionDecomposition& region = constants.region;
  tau0_ = tau0;
  n_ = constants.n;
  r_ = constants.r;
  m_ = constants.m;
  q0_ = q0;
  v0_ = v0;
  const Eigen::MatrixXd& split = region.SplitOf();
  const int nw = n_ - r_;
  a0_.noalias() = split.topRows(r_) * q0;
  a0_rate_.noalias() = split.topRows(r_) * v0;
  if (m_ > 0) {
    eta0_.resize(m_);
    eta0_.noalias() = region.V_inverse().leftCols(nw) * (split.bottomRows(nw) * q0).cast<Complexd>();
    eta0_.noalias() += region.V_inverse().rightCols(nw) * (split.bottomRows(nw) * v0).cast<Complexd>();
  }
  const std::size_t terms = constants.rates.size();
  modal_.resize(terms);
  free_.resize(terms);
  for (std::size_t t = 0; t < terms; ++t) {
    const Complexd phase = std::exp(constants.rates[t] * tau0);
    modal_[t] = region.modal_forcing()[t] * phase;
    free_[t] = region.free_forcing()[t] * phase;
  }
}

void SystemArc::At(double s, ArcPoint* point) const {
  if (s == 0.0) {
    AtStart(point);
    return;
  }
  ArcPoint& p = *point;
  p.s = s;
  const std::size_t terms = c_->rates.size();
  p.e_mu.resize(static_cast<Eigen::Index>(terms));
  Eigen::VectorXcd& e_mu = p.e_mu;
  for (std::size_t t = 0; t < terms; ++t) {
    const int partner = c_->term_conjugate_of[t];
    e_mu(t) = partner >= 0 ? std::conj(e_mu(partner))
                           : std::exp(c_->rates[t] * s);
  }
  if (m_ > 0) {
    const Eigen::VectorXcd& lambda = c_->region.eigenvalues();
    p.delta_eta.resize(m_);
    for (int d = 0; d < 4; ++d) p.eta[d].resize(m_);
    for (int k = 0; k < m_; ++k) {
      if (const int j = c_->conjugate_of[static_cast<std::size_t>(k)]; j >= 0) {
        p.delta_eta(k) = std::conj(p.delta_eta(j));
        for (int d = 0; d < 4; ++d) p.eta[d](k) = std::conj(p.eta[d](j));
        continue;
      }
      const Complexd x = lambda(k) * s;
      const Complexd e_lambda = std::exp(x);
      // e^(lambda s) - 1 without cancellation for a small lambda s.
      const Complexd e_lambda_minus_one =
          std::norm(x) < phi_detail::kSeriesRadius * phi_detail::kSeriesRadius
              ? x * Phi1Series(x)
              : e_lambda - 1.0;
      Complexd delta = e_lambda_minus_one * eta0_(k);
      Complexd forced[3] = {0.0, 0.0, 0.0};  // sum G e^(mu s) mu^j, j = 0..2
      for (std::size_t t = 0; t < terms; ++t) {
        const Complexd g = modal_[t](k);
        if (g == 0.0) continue;
        delta += g * Convolution(lambda(k), c_->rates[t], s, e_lambda, e_mu(t), c_->inverse_gap[t](k));
        const Complexd ge = g * e_mu(t);
        forced[0] += ge;
        forced[1] += ge * c_->rates[t];
        forced[2] += ge * c_->rates[t] * c_->rates[t];
      }
      p.delta_eta(k) = delta;
      p.eta[0](k) = eta0_(k) + delta;
      for (int d = 1; d < 4; ++d) p.eta[d](k) = lambda(k) * p.eta[d - 1](k) + forced[d - 1];
    }
  }
  if (r_ > 0) {
    p.delta_a = a0_rate_ * s;
    p.delta_a_rate.setZero(r_);
    p.a[2].setZero(r_);
    p.a[3].setZero(r_);
    Complexd phi1 = 1.0, phi2 = 0.5;
    for (std::size_t t = 0; t < terms; ++t) {
      const Complexd mu = c_->rates[t];
      if (c_->term_conjugate_of[t] >= 0) {
        // The conjugate term's phi, computed just before (pairs are adjacent).
        phi1 = std::conj(phi1);
        phi2 = std::conj(phi2);
      } else if (mu == 0.0) {
        phi1 = 1.0;
        phi2 = 0.5;
      } else {
        FreePhi(mu.imag() * s, e_mu(t), &phi1, &phi2);
      }
      p.delta_a += (free_[t] * (s * s * phi2)).real();
      p.delta_a_rate += (free_[t] * (s * phi1)).real();
      p.a[2] += (free_[t] * e_mu(t)).real();
      p.a[3] += (free_[t] * (e_mu(t) * mu)).real();
    }
  }
}

// The arc's start, where every exponential is 1 and every increment 0: what At(0) gives,
// without its exponentials and series (every arc's scan begins here).
void SystemArc::AtStart(ArcPoint* point) const {
  ArcPoint& p = *point;
  p.s = 0.0;
  const std::size_t terms = c_->rates.size();
  p.e_mu.setOnes(static_cast<Eigen::Index>(terms));
  if (m_ > 0) {
    const Eigen::VectorXcd& lambda = c_->region.eigenvalues();
    p.delta_eta.setZero(m_);
    p.eta[0] = eta0_;
    for (int d = 1; d < 4; ++d) p.eta[d].resize(m_);
    for (int k = 0; k < m_; ++k) {
      if (const int j = c_->conjugate_of[static_cast<std::size_t>(k)]; j >= 0) {
        for (int d = 0; d < 4; ++d) p.eta[d](k) = std::conj(p.eta[d](j));
        continue;
      }
      Complexd forced[3] = {0.0, 0.0, 0.0};  // sum G mu^j, j = 0..2
      for (std::size_t t = 0; t < terms; ++t) {
        const Complexd g = modal_[t](k);
        if (g == 0.0) continue;
        forced[0] += g;
        forced[1] += g * c_->rates[t];
        forced[2] += g * c_->rates[t] * c_->rates[t];
      }
      for (int d = 1; d < 4; ++d) p.eta[d](k) = lambda(k) * p.eta[d - 1](k) + forced[d - 1];
    }
  }
  if (r_ > 0) {
    p.delta_a.setZero(r_);
    p.delta_a_rate.setZero(r_);
    p.a[2].setZero(r_);
    p.a[3].setZero(r_);
    for (std::size_t t = 0; t < terms; ++t) {
      p.a[2] += free_[t].real();
      p.a[3] += (free_[t] * c_->rates[t]).real();
    }
  }
}

void SystemArc::StateAt(const ArcPoint& p, Eigen::VectorXd* q, Eigen::VectorXd* v) const {
  const int nw = n_ - r_;
  *q = q0_;
  *v = v0_;
  if (r_ > 0) {
    q->noalias() += c_->region.Z() * p.delta_a;
    v->noalias() += c_->region.Z() * p.delta_a_rate;
  }
  if (m_ > 0) {
    // Re(V_b delta_eta) and Re(V_v delta_eta) in one product, into scratch kept between calls.
    modal_scratch_.resize(2 * static_cast<Eigen::Index>(nw));
    modal_scratch_.noalias() = c_->region.V() * p.delta_eta;
    real_scratch_ = modal_scratch_.real();
    q->noalias() += c_->region.W() * real_scratch_.head(nw);
    v->noalias() += c_->region.W() * real_scratch_.tail(nw);
  }
}

Eigen::VectorXd SystemArc::Displacement(const ArcPoint& p) const {
  const int nw = n_ - r_;
  Eigen::VectorXd q = q0_;
  if (r_ > 0) q += c_->region.Z() * p.delta_a;
  if (m_ > 0) q += c_->region.W() * (c_->region.V().topRows(nw) * p.delta_eta).real();
  return q;
}

Eigen::VectorXd SystemArc::Velocity(const ArcPoint& p) const {
  const int nw = n_ - r_;
  Eigen::VectorXd v = v0_;
  if (r_ > 0) v += c_->region.Z() * p.delta_a_rate;
  if (m_ > 0) v += c_->region.W() * (c_->region.V().bottomRows(nw) * p.delta_eta).real();
  return v;
}

Eigen::VectorXd SystemArc::Acceleration(const ArcPoint& p) const {
  const int nw = n_ - r_;
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n_);
  if (r_ > 0) a += c_->region.Z() * p.a[2];
  if (m_ > 0) a += c_->region.W() * (c_->region.V().bottomRows(nw) * p.eta[1]).real();
  return a;
}

ArcFunctional SystemArc::Functional(const ArcFunctionalShape& shape) const {
  ArcFunctional f;
  f.shape = &shape;
  f.value0 = shape.direction.dot(q0_);
  f.rate0 = shape.direction.dot(v0_);
  return f;
}

ArcFunctional SystemArc::Functional(const Eigen::VectorXd& c) const {
  ArcFunctional f;
  f.owned = std::make_shared<const ArcFunctionalShape>(c_->Shape(c));
  f.shape = f.owned.get();
  f.value0 = c.dot(q0_);
  f.rate0 = c.dot(v0_);
  return f;
}

double SystemArc::Value(const ArcFunctional& f, const ArcPoint& p, int n) const {
  switch (n) {
    case 0:
      return f.value0 + (m_ > 0 ? (f.shape->modal * p.delta_eta).value().real() : 0.0) +
             (r_ > 0 ? f.shape->free.dot(p.delta_a) : 0.0);
    case 1:
      return f.rate0 + (m_ > 0 ? (f.shape->modal_rate * p.delta_eta).value().real() : 0.0) +
             (r_ > 0 ? f.shape->free.dot(p.delta_a_rate) : 0.0);
    default:  // b^(n) = V_v eta^(n-1)
      return (m_ > 0 ? (f.shape->modal_rate * p.eta[n - 1]).value().real() : 0.0) +
             (r_ > 0 ? f.shape->free.dot(p.a[n]) : 0.0);
  }
}

namespace {

// |z| by the square root of its norm: hypot's care for overflow is std::abs's cost, and
// it is only needed outside 1e+-145, where std::abs takes over.
double Modulus(Complexd z) {
  const double norm = std::norm(z);
  return norm > 1e-290 && norm < 1e290 ? std::sqrt(norm) : std::abs(z);
}

// x^n for a small whole n >= 0 (std::pow's general path is the cost otherwise).
double Power(double x, int n) {
  double out = 1.0;
  for (int j = 0; j < n; ++j) out *= x;
  return out;
}

}  // namespace

double SystemArc::DerivativeBound(const ArcFunctional& f, const ArcPoint& p, int n,
                                  double h) const {
  double bound = 0.0;
  const std::size_t terms = c_->rates.size();
  for (int k = 0; k < m_; ++k) {
    const double c = f.shape->modal_abs(k);
    if (c == 0.0) continue;
    const double l = c_->lambda_abs(k);
    const double ln = Power(l, n);
    if (c_->secular[static_cast<std::size_t>(k)]) {
      // eta^(n)(s + d) = lambda^n e^(lambda d) eta(s) + sum_tau G e^(mu s) d^n/dd^n E(d):
      // |d^n E| <= sum_j |lambda|^j |mu|^(n-1-j) + |lambda|^n d.
      double mode = ln * Modulus(p.eta[0](k));
      for (std::size_t t = 0; t < terms; ++t) {
        const double g = c_->modal_abs[t](k);
        if (g == 0.0) continue;
        const double mu = c_->rate_abs[t];
        double e = ln * h;
        for (int j = 0; j < n; ++j) e += Power(l, j) * Power(mu, n - 1 - j);
        mode += g * e;
      }
      bound += c * mode;
      continue;
    }
    // The transient e^(lambda s) (eta(s) - forced part at s), which only decays.
    Complexd transient = p.eta[0](k);
    for (std::size_t t = 0; t < terms; ++t) {
      transient -= modal_[t](k) * p.e_mu(t) * c_->inverse_gap[t](k);
    }
    bound += c * ln * Modulus(transient);
  }
  for (std::size_t t = 0; t < terms; ++t) {
    const double mu = c_->rate_abs[t];
    bound += Power(mu, n) * f.shape->forced[t];
    if (r_ > 0 && n >= 2) bound += Power(mu, n - 2) * f.shape->free_forced[t];
  }
  return bound;
}

Eigen::MatrixXd SystemArc::Transition(double s) const {
  const int nw = n_ - r_;
  const Eigen::MatrixXd& split = c_->region.SplitOf();
  const Eigen::Index states = 2 * static_cast<Eigen::Index>(n_);
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(states, states);
  if (r_ > 0) {
    const Eigen::MatrixXd zs = c_->region.Z() * split.topRows(r_);
    phi.topLeftCorner(n_, n_) += zs;
    phi.topRightCorner(n_, n_) += s * zs;
    phi.bottomRightCorner(n_, n_) += zs;
  }
  if (m_ > 0) {
    const Eigen::VectorXcd exponentials = (c_->region.eigenvalues() * s).array().exp();
    const Eigen::MatrixXd e =
        (c_->region.V() * exponentials.asDiagonal() * c_->region.V_inverse()).real();
    const Eigen::MatrixXd& w = c_->region.W();
    const Eigen::MatrixXd sb = split.bottomRows(nw);
    phi.topLeftCorner(n_, n_) += w * e.topLeftCorner(nw, nw) * sb;
    phi.topRightCorner(n_, n_) += w * e.topRightCorner(nw, nw) * sb;
    phi.bottomLeftCorner(n_, n_) += w * e.bottomLeftCorner(nw, nw) * sb;
    phi.bottomRightCorner(n_, n_) += w * e.bottomRightCorner(nw, nw) * sb;
  }
  return phi;
}

}  // namespace gearrattle::core::internal

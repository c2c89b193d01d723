#include "system_dynamics.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "gearrattle/input_error.h"

namespace gearrattle::core::internal {
namespace {

Eigen::MatrixXd ToMatrix(const SystemModel::Matrix& rows, int n) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
    for (int j = 0; j < n; ++j) m(i, j) = rows[i][j];
  }
  return m;
}

Eigen::VectorXd ToVector(const std::vector<double>& x, int n) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < static_cast<int>(x.size()); ++i) v(i) = x[i];
  return v;
}

// The orthonormal null space of a positive semidefinite matrix: its eigenvectors whose
// eigenvalues are below 1e-12 of the largest (the rounding of the eigensolver).
Eigen::MatrixXd NullSpace(const Eigen::MatrixXd& psd) {
  const int n = static_cast<int>(psd.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(psd);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  std::vector<int> null;
  for (int i = 0; i < n; ++i) {
    if (!(largest > 0.0) || eigen.eigenvalues()(i) <= 1e-12 * largest) null.push_back(i);
  }
  Eigen::MatrixXd z(n, static_cast<int>(null.size()));
  for (int j = 0; j < static_cast<int>(null.size()); ++j) z.col(j) = eigen.eigenvectors().col(null[j]);
  return z;
}

// a / (largest |entry|), or zero for a zero matrix: stiffness and damping have different
// units, and only their common null space is wanted.
Eigen::MatrixXd Normalized(const Eigen::MatrixXd& a) {
  const double size = a.cwiseAbs().maxCoeff();
  return size > 0.0 ? Eigen::MatrixXd(a / size) : Eigen::MatrixXd::Zero(a.rows(), a.cols());
}

}  // namespace

SystemDynamics::SystemDynamics(const SystemModel& model)
    : n_(model.size()), omega_(model.Omega()), period_(model.Period()),
      mass_(ToMatrix(model.mass, n_)), stiffness_(ToMatrix(model.stiffness, n_)),
      damping_(ToMatrix(model.damping, n_)), coordinates_(model.coordinates) {
  inverse_mass_ = mass_.llt().solve(Eigen::MatrixXd::Identity(n_, n_));
  for (const ClearanceSpec& c : model.clearances) {
    SystemElement e;
    e.name = c.name;
    e.direction = ToVector(c.direction, n_);
    if (c.upper) e.upper = *c.upper;
    if (c.lower) e.lower = *c.lower;
    e.stiffness = c.stiffness;
    e.damping = c.damping;
    elements_.push_back(std::move(e));
  }
  forcing_.push_back({Complexd(0.0, 0.0), ToVector(model.forcing.mean, n_).cast<Complexd>()});
  highest_rate_ = omega_;
  for (const SystemHarmonic& h : model.forcing.harmonics) {
    const double rate = h.order * omega_;
    highest_rate_ = std::max(highest_rate_, rate);
    Eigen::VectorXcd amplitude(n_);
    for (int i = 0; i < n_; ++i) {
      const double phase = h.phase_rad.empty() ? 0.0 : h.phase_rad[i];
      // A sin(theta) = A e^(i theta) / 2i + conj.
      amplitude(i) = h.amplitude[i] * std::polar(1.0, phase) / Complexd(0.0, 2.0);
    }
    forcing_.push_back({Complexd(0.0, rate), amplitude});
    forcing_.push_back({Complexd(0.0, -rate), amplitude.conjugate()});
  }
}

Eigen::VectorXd SystemDynamics::Force(double t) const {
  Eigen::VectorXd f = forcing_.front().amplitude.real();
  for (std::size_t k = 1; k < forcing_.size(); ++k) {
    f += (forcing_[k].amplitude * std::exp(forcing_[k].rate * t)).real();
  }
  return f;
}

RegionKey SystemDynamics::RegionOf(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  RegionKey key = 0;
  for (int e = 0; e < static_cast<int>(elements_.size()); ++e) {
    const SystemElement& el = elements_[e];
    const double g = el.direction.dot(q);
    const double rate = el.direction.dot(v);
    ElementState state = ElementState::kFree;
    if (el.has_upper() && (g > el.upper || (g == el.upper && rate > 0.0))) {
      state = ElementState::kUpper;
    } else if (el.has_lower() && (g < el.lower || (g == el.lower && rate < 0.0))) {
      state = ElementState::kLower;
    }
    key = WithState(key, e, state);
  }
  return key;
}

Eigen::MatrixXd SystemDynamics::RegionStiffness(RegionKey key) const {
  Eigen::MatrixXd k = stiffness_;
  for (int e = 0; e < static_cast<int>(elements_.size()); ++e) {
    if (StateOf(key, e) == ElementState::kFree) continue;
    const Eigen::VectorXd& w = elements_[e].direction;
    k += elements_[e].stiffness * w * w.transpose();
  }
  return k;
}

Eigen::MatrixXd SystemDynamics::RegionDamping(RegionKey key) const {
  Eigen::MatrixXd c = damping_;
  for (int e = 0; e < static_cast<int>(elements_.size()); ++e) {
    if (StateOf(key, e) == ElementState::kFree) continue;
    const Eigen::VectorXd& w = elements_[e].direction;
    c += elements_[e].damping * w * w.transpose();
  }
  return c;
}

Eigen::VectorXd SystemDynamics::RegionOffsetForce(RegionKey key) const {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n_);
  for (int e = 0; e < static_cast<int>(elements_.size()); ++e) {
    const ElementState state = StateOf(key, e);
    if (state == ElementState::kFree) continue;
    const SystemElement& el = elements_[e];
    d += el.stiffness * (state == ElementState::kUpper ? el.upper : el.lower) * el.direction;
  }
  return d;
}

const RegionDecomposition& SystemDynamics::Region(RegionKey key) const {
  auto found = regions_.find(key);
  if (found == regions_.end()) {
    found = regions_.emplace(key, std::make_unique<RegionDecomposition>(*this, key)).first;
  }
  return *found->second;
}

RegionDecomposition::RegionDecomposition(const SystemDynamics& dynamics, RegionKey key)
    : key_(key) {
  const int n = dynamics.size();
  const Eigen::MatrixXd& m = dynamics.mass();
  const Eigen::MatrixXd k = dynamics.RegionStiffness(key);
  const Eigen::MatrixXd c = dynamics.RegionDamping(key);
  damping_trace_ = (dynamics.inverse_mass() * c).trace();

  z_ = NullSpace(Normalized(k) + Normalized(c));
  r_ = static_cast<int>(z_.cols());
  if (r_ == 0) {
    w_ = Eigen::MatrixXd::Identity(n, n);
    split_ = w_;
  } else {
    // W: the orthogonal complement of M Z, so that Z^T M W = 0.
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(m * z_);
    const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
    w_ = q.rightCols(n - r_);
    Eigen::MatrixXd t(n, n);
    t << z_, w_;
    split_ = t.inverse();
  }
  const int nw = n - r_;
  m_ = 2 * nw;

  const Eigen::VectorXd offset = dynamics.RegionOffsetForce(key);
  Eigen::MatrixXd mw_inverse_wt;  // M_W^-1 W^T
  if (nw > 0) {
    const Eigen::MatrixXd mw = w_.transpose() * m * w_;
    const Eigen::LLT<Eigen::MatrixXd> mw_llt(mw);
    mw_inverse_wt = mw_llt.solve(w_.transpose());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m_, m_);
    a.topRightCorner(nw, nw) = Eigen::MatrixXd::Identity(nw, nw);
    a.bottomLeftCorner(nw, nw) = -mw_llt.solve(w_.transpose() * k * w_);
    a.bottomRightCorner(nw, nw) = -mw_llt.solve(w_.transpose() * c * w_);
    const Eigen::EigenSolver<Eigen::MatrixXd> eigen(a);
    lambda_ = eigen.eigenvalues();
    v_ = eigen.eigenvectors();
    // A zero eigenvalue comes out as a few ulps of the largest: make it exactly zero, so
    // that a drift under a constant force is the exact secular term.
    const double scale = std::max(lambda_.cwiseAbs().maxCoeff(), 1e-300);
    for (int i = 0; i < m_; ++i) {
      if (std::abs(lambda_(i)) < 1e-11 * scale) lambda_(i) = 0.0;
    }
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(v_);
    const double condition = svd.singularValues()(0) / svd.singularValues()(m_ - 1);
    // Above this the eigenvectors are too close to dependent for V^-1 to keep more than
    // a few digits (a critically damped mode, two coinciding modes).
    constexpr double kMaxCondition = 1e10;
    if (!(condition < kMaxCondition)) {
      std::ostringstream text;
      text << "the region's modes cannot be separated reliably (eigenvector condition "
           << condition << "): a critically damped or repeated mode";
      failure_ = text.str();
      return;
    }
    v_inverse_ = v_.inverse();
  }
  const Eigen::MatrixXd zmz_inverse_zt =
      r_ > 0 ? Eigen::MatrixXd((z_.transpose() * m * z_).llt().solve(z_.transpose()))
             : Eigen::MatrixXd(0, n);
  const std::vector<ForcingTerm>& terms = dynamics.forcing();
  for (std::size_t t = 0; t < terms.size(); ++t) {
    Eigen::VectorXcd force = terms[t].amplitude;
    free_forcing_.push_back(zmz_inverse_zt.cast<Complexd>() * force);
    if (t == 0) force += offset.cast<Complexd>();  // the contacts' offset, Z^T d_R = 0
    if (nw > 0) {
      Eigen::VectorXcd b = Eigen::VectorXcd::Zero(m_);
      b.tail(nw) = mw_inverse_wt.cast<Complexd>() * force;
      modal_forcing_.push_back(v_inverse_ * b);
    } else {
      modal_forcing_.emplace_back(0);
    }
  }
}

std::optional<std::string> UnrestrainedDriftDirection(const SystemModel& model) {
  const int n = model.size();
  Eigen::MatrixXd reach = Normalized(ToMatrix(model.stiffness, n)) +
                          Normalized(ToMatrix(model.damping, n));
  for (const ClearanceSpec& c : model.clearances) {
    const Eigen::VectorXd w = ToVector(c.direction, n);
    reach += w * w.transpose() / w.squaredNorm();
  }
  const Eigen::MatrixXd z = NullSpace(reach);
  const Eigen::VectorXd mean = ToVector(model.forcing.mean, n);
  const Eigen::VectorXd along = z * (z.transpose() * mean);
  if (z.cols() == 0 || !(along.norm() > 1e-12 * mean.norm())) return std::nullopt;
  const Eigen::VectorXd direction = along / along.norm();
  std::ostringstream text;
  text << "[";
  for (int i = 0; i < n; ++i) text << (i > 0 ? ", " : "") << FormatDouble(direction(i));
  text << "] (" << FormatDouble(mean.dot(direction)) << " along it)";
  return text.str();
}

}  // namespace gearrattle::core::internal

#include "core/association.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/angles.hpp"

namespace slamlab {

double chi_square_quantile_even_dof(int dof, double probability) {
  if (dof < 2 || dof % 2 != 0) {
    throw std::invalid_argument("chi_square_quantile_even_dof: dof must be even and >= 2, got " +
                                std::to_string(dof));
  }
  if (!(probability > 0.0)) return 0.0;
  if (!(probability < 1.0)) return std::numeric_limits<double>::infinity();
  const int k = dof / 2;
  const double tail = 1.0 - probability;
  if (k == 1) return -2.0 * std::log1p(-probability);  // exp(-x/2) = 1 - p
  // Upper tail exp(-h) sum_{i<k} h^i / i! with h = x / 2, summed in logs (a running
  // log-sum-exp) so that neither exp(-h) nor h^i over- or underflows for many pairings.
  auto upper_tail = [k](double x) {
    const double h = 0.5 * x;
    if (h <= 0.0) return 1.0;
    const double log_h = std::log(h);
    double log_term = -h, log_sum = -h;  // i = 0
    for (int i = 1; i < k; ++i) {
      log_term += log_h - std::log(static_cast<double>(i));
      const double hi = std::max(log_sum, log_term), lo = std::min(log_sum, log_term);
      log_sum = hi + std::log1p(std::exp(lo - hi));
    }
    return std::exp(log_sum);
  };
  double lo = 0.0, hi = std::max(1.0, static_cast<double>(dof));
  while (upper_tail(hi) > tail) {
    lo = hi;
    hi *= 2.0;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (upper_tail(mid) > tail ? lo : hi) = mid;
  }
  return hi;
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// chi-square(2 k) quantiles of one probability for k = 0, 1, ...; cached per thread
// because FastSLAM calls associate() once per particle with the same gate.
double joint_threshold(int pairings, double probability) {
  thread_local double cached_probability = -1.0;
  thread_local std::vector<double> cached{0.0};
  if (cached_probability != probability) {
    cached_probability = probability;
    cached.assign(1, 0.0);
  }
  while (static_cast<int>(cached.size()) <= pairings) {
    cached.push_back(
        chi_square_quantile_even_dof(2 * static_cast<int>(cached.size()), probability));
  }
  return cached[static_cast<std::size_t>(pairings)];
}

// One individually compatible pairing of a sighting.
struct Compatible {
  int candidate = -1;
  double d2 = 0.0;
};

class Problem {
 public:
  Problem(const AssociationParams& params, const AssociationInput& input)
      : params_(params), in_(input) {
    const Eigen::Index dim = input.P.rows();
    if (input.P.cols() != dim || dim < 3) {
      throw std::invalid_argument("associate: P must be square and at least 3x3");
    }
    if (!input.z_signature.empty() && input.z_signature.size() != input.z.size()) {
      throw std::invalid_argument("associate: z_signature and z differ in length");
    }
    for (const AssociationInput::Candidate& c : input.candidates) {
      if (c.offset >= 0 && (c.offset < 3 || c.offset + 2 > dim)) {
        throw std::invalid_argument("associate: candidate " + std::to_string(c.id) +
                                    " has offset " + std::to_string(c.offset) +
                                    " outside P of size " + std::to_string(dim));
      }
    }
    // The innovation covariance of a candidate, H P H^T + Q, does not depend on which
    // sighting it is paired with: factor it once per candidate.
    const std::size_t m = input.candidates.size();
    S_.resize(m);
    S_ok_.assign(m, false);
    llt_.resize(m);
    for (std::size_t j = 0; j < m; ++j) {
      S_[j] = cross(static_cast<int>(j), static_cast<int>(j)) + input.sensor_cov;
      llt_[j].compute(S_[j]);
      S_ok_[j] = llt_[j].info() == Eigen::Success && S_[j].allFinite();
    }
  }

  int sightings() const { return static_cast<int>(in_.z.size()); }
  int candidates() const { return static_cast<int>(in_.candidates.size()); }

  // H_a P H_b^T for candidates a and b: the robot block plus the landmark blocks, O(1).
  Eigen::Matrix2d cross(int a, int b) const {
    const AssociationInput::Candidate& ca = in_.candidates[static_cast<std::size_t>(a)];
    const AssociationInput::Candidate& cb = in_.candidates[static_cast<std::size_t>(b)];
    const Eigen::MatrixXd& P = in_.P;
    Eigen::Matrix2d out = ca.H_pose * P.topLeftCorner<3, 3>() * cb.H_pose.transpose();
    if (cb.offset >= 0) out += ca.H_pose * P.block<3, 2>(0, cb.offset) * cb.H_landmark.transpose();
    if (ca.offset >= 0) {
      out += ca.H_landmark * P.block<2, 3>(ca.offset, 0) * cb.H_pose.transpose();
      if (cb.offset >= 0) {
        out += ca.H_landmark * P.block<2, 2>(ca.offset, cb.offset) * cb.H_landmark.transpose();
      }
    }
    return out;
  }

  Eigen::Vector2d innovation(int i, int j) const {
    const Eigen::Vector2d& z = in_.z[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& z_hat = in_.candidates[static_cast<std::size_t>(j)].z_hat;
    return Eigen::Vector2d(z(0) - z_hat(0), angle_diff(z(1), z_hat(1)));
  }

  bool signature_allows(int i, int j) const {
    if (!params_.use_signature || in_.z_signature.empty()) return true;
    const int zs = in_.z_signature[static_cast<std::size_t>(i)];
    const int cs = in_.candidates[static_cast<std::size_t>(j)].signature;
    return zs == 0 || cs == 0 || zs == cs;
  }

  // Squared Mahalanobis distance of sighting i to candidate j alone; infinity when the
  // signatures differ or S is not positive definite.
  double distance2(int i, int j) const {
    if (!signature_allows(i, j) || !S_ok_[static_cast<std::size_t>(j)]) return kInfinity;
    const Eigen::Vector2d nu = innovation(i, j);
    const double d2 = nu.dot(llt_[static_cast<std::size_t>(j)].solve(nu));
    return std::isfinite(d2) ? d2 : kInfinity;
  }

  const Eigen::Matrix2d& S(int j) const { return S_[static_cast<std::size_t>(j)]; }

  // Whether candidates a and b are interchangeable: known exactly (no state block), with the
  // same predicted sighting, Jacobian and signature, so that swapping them in any hypothesis
  // changes neither its pairings' count nor, bit for bit, its joint NIS.
  bool twins(int a, int b) const {
    const AssociationInput::Candidate& ca = in_.candidates[static_cast<std::size_t>(a)];
    const AssociationInput::Candidate& cb = in_.candidates[static_cast<std::size_t>(b)];
    return ca.offset < 0 && cb.offset < 0 && ca.signature == cb.signature && ca.z_hat == cb.z_hat &&
           ca.H_pose == cb.H_pose;
  }

 private:
  const AssociationParams& params_;
  const AssociationInput& in_;
  std::vector<Eigen::Matrix2d> S_;
  std::vector<bool> S_ok_;
  std::vector<Eigen::LLT<Eigen::Matrix2d>> llt_;
};

// Greedy nearest neighbour: all individually compatible pairings, shortest first.
void nearest_neighbour(const std::vector<std::vector<Compatible>>& compatible, int candidates,
                       AssociationResult* result) {
  struct Pairing {
    double d2;
    int z, candidate;
  };
  std::vector<Pairing> all;
  for (std::size_t i = 0; i < compatible.size(); ++i) {
    for (const Compatible& c : compatible[i])
      all.push_back({c.d2, static_cast<int>(i), c.candidate});
  }
  std::sort(all.begin(), all.end(), [](const Pairing& a, const Pairing& b) {
    if (a.d2 != b.d2) return a.d2 < b.d2;
    return a.z != b.z ? a.z < b.z : a.candidate < b.candidate;
  });
  std::vector<bool> taken(static_cast<std::size_t>(candidates), false);
  for (const Pairing& p : all) {
    int& assigned = result->candidate_of_z[static_cast<std::size_t>(p.z)];
    if (assigned >= 0 || taken[static_cast<std::size_t>(p.candidate)]) continue;
    assigned = p.candidate;
    taken[static_cast<std::size_t>(p.candidate)] = true;
    result->joint_nis += p.d2;
  }
}

// Joint compatibility branch and bound. The hypothesis is grown one sighting at a time;
// the Cholesky factor L of its joint innovation covariance and the whitened innovation
// y = L^-1 nu are extended by two rows per pairing (a bordered Cholesky step, O(k^2) for k
// pairings), so the joint NIS |y|^2 of every node costs no refactorization. The NIS never
// decreases as pairings are added (a Schur complement is positive definite), which bounds
// ties: a branch that cannot beat the best count, or only tie it with a larger NIS, is cut.
class Jcbb {
 public:
  Jcbb(const Problem& problem, const AssociationParams& params,
       std::vector<std::vector<Compatible>> compatible)
      : problem_(problem), params_(params), compatible_(std::move(compatible)) {
    // Sightings with no compatible candidate never pair: leave them out of the tree.
    // The rest go fewest candidates first, which tightens the bound early.
    for (std::size_t i = 0; i < compatible_.size(); ++i) {
      if (!compatible_[i].empty()) order_.push_back(static_cast<int>(i));
    }
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
      return compatible_[static_cast<std::size_t>(a)].size() <
             compatible_[static_cast<std::size_t>(b)].size();
    });
    const auto n = static_cast<Eigen::Index>(order_.size());
    L_ = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    y_ = Eigen::VectorXd::Zero(2 * n);
    nis_.assign(order_.size() + 1, 0.0);
    paired_.reserve(order_.size());
    used_.assign(static_cast<std::size_t>(problem.candidates()), false);
    // Landmarks at one spot (a known map listing a post twice) make every permutation of
    // their pairings an equal hypothesis: n! leaves of one value. Only the hypotheses that
    // use interchangeable candidates in index order are searched, which keeps one of each
    // set of equals and so the same best hypothesis.
    earlier_twin_.assign(static_cast<std::size_t>(problem.candidates()), -1);
    for (int b = 0; b < problem.candidates(); ++b) {
      for (int a = b - 1; a >= 0; --a) {
        if (problem.twins(a, b)) {
          earlier_twin_[static_cast<std::size_t>(b)] = a;
          break;
        }
      }
    }
    current_.assign(static_cast<std::size_t>(problem.sightings()), -1);
    best_ = current_;
  }

  void run(AssociationResult* result) {
    search(0);
    result->candidate_of_z = best_;
    result->joint_nis = best_nis_;
    result->nodes = nodes_;
    result->budget_exhausted = nodes_ >= params_.jcbb_max_nodes;
  }

 private:
  void search(std::size_t level) {
    ++nodes_;
    const int k = static_cast<int>(paired_.size());
    if (level == order_.size()) {
      if (k > best_count_ || (k == best_count_ && nis_[static_cast<std::size_t>(k)] < best_nis_)) {
        best_count_ = k;
        best_nis_ = nis_[static_cast<std::size_t>(k)];
        best_ = current_;
      }
      return;
    }
    const int remaining = static_cast<int>(order_.size() - level - 1);  // after this one
    const int i = order_[level];
    for (const Compatible& c : compatible_[static_cast<std::size_t>(i)]) {
      if (nodes_ >= params_.jcbb_max_nodes) return;
      if (used_[static_cast<std::size_t>(c.candidate)]) continue;
      const int twin = earlier_twin_[static_cast<std::size_t>(c.candidate)];
      if (twin >= 0 && !used_[static_cast<std::size_t>(twin)]) continue;
      if (!can_improve(k + 1 + remaining, nis_[static_cast<std::size_t>(k)])) break;
      // A pairing tried costs a bordered Cholesky step whether or not it is kept: it counts
      // against the budget like a node, so a wide tree that prunes at the gate is bounded too.
      ++nodes_;
      double nis = 0.0;
      if (!extend(i, c.candidate, k, &nis)) continue;
      if (nis > joint_threshold(k + 1, params_.pairing_gate_probability)) continue;
      if (!can_improve(k + 1 + remaining, nis)) continue;
      nis_[static_cast<std::size_t>(k + 1)] = nis;
      paired_.push_back(c.candidate);
      used_[static_cast<std::size_t>(c.candidate)] = true;
      current_[static_cast<std::size_t>(i)] = c.candidate;
      search(level + 1);
      current_[static_cast<std::size_t>(i)] = -1;
      used_[static_cast<std::size_t>(c.candidate)] = false;
      paired_.pop_back();
    }
    // The star branch: sighting i left unpaired.
    if (nodes_ < params_.jcbb_max_nodes &&
        can_improve(k + remaining, nis_[static_cast<std::size_t>(k)])) {
      search(level + 1);
    }
  }

  // Whether a hypothesis reaching `count` pairings with joint NIS at least `nis` could still
  // replace the best one.
  bool can_improve(int count, double nis) const {
    return count > best_count_ || (count == best_count_ && nis < best_nis_);
  }

  // Borders L and y with the pairing (sighting i, candidate j) as pairing number k;
  // false when the extended covariance is not positive definite.
  bool extend(int i, int j, int k, double* nis) {
    const Eigen::Index r = 2 * static_cast<Eigen::Index>(k);
    Eigen::Matrix<double, Eigen::Dynamic, 2> C(r, 2);  // Cov(earlier innovations, this one)
    for (int a = 0; a < k; ++a) {
      C.middleRows<2>(2 * a) = problem_.cross(paired_[static_cast<std::size_t>(a)], j);
    }
    Eigen::Matrix<double, Eigen::Dynamic, 2> B(r, 2);  // L^-1 C: the new rows' left part
    if (r > 0) B = L_.topLeftCorner(r, r).triangularView<Eigen::Lower>().solve(C);
    const Eigen::Matrix2d schur = problem_.S(j) - B.transpose() * B;
    const Eigen::LLT<Eigen::Matrix2d> llt(schur);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::Matrix2d L22 = llt.matrixL();
    if (!(L22(0, 0) > 0.0) || !(L22(1, 1) > 0.0)) return false;
    Eigen::Vector2d rhs = problem_.innovation(i, j);
    if (r > 0) rhs -= B.transpose() * y_.head(r);
    const Eigen::Vector2d y2 = L22.triangularView<Eigen::Lower>().solve(rhs);
    if (!y2.allFinite()) return false;
    if (r > 0) L_.block(r, 0, 2, r) = B.transpose();
    L_.block<2, 2>(r, r) = L22;
    y_.segment<2>(r) = y2;
    *nis = nis_[static_cast<std::size_t>(k)] + y2.squaredNorm();
    return true;
  }

  const Problem& problem_;
  const AssociationParams& params_;
  std::vector<std::vector<Compatible>> compatible_;
  std::vector<int> order_;  // sightings in search order
  Eigen::MatrixXd L_;       // rows 2a, 2a+1: pairing a of the current path
  Eigen::VectorXd y_;
  std::vector<double> nis_;  // joint NIS after a pairings
  std::vector<int> paired_;  // candidates of the current path's pairings
  std::vector<bool> used_;
  std::vector<int> earlier_twin_;  // per candidate: the last interchangeable one before it
  std::vector<int> current_;       // candidate per sighting on the current path
  std::vector<int> best_;
  int best_count_ = 0;
  double best_nis_ = 0.0;
  long nodes_ = 0;
};

}  // namespace

namespace {
thread_local long budget_exhaustions = 0;
}  // namespace

long jcbb_budget_exhaustions_on_this_thread() { return budget_exhaustions; }

AssociationResult associate(const AssociationParams& params, const AssociationInput& input) {
  const std::size_t n = input.z.size();
  AssociationResult result;
  result.candidate_of_z.assign(n, -1);
  result.starts_landmark.assign(n, false);
  result.nearest_d2.assign(n, kInfinity);
  if (params.method == AssociationMethod::kKnown) return result;

  const Problem problem(params, input);
  const double gate = joint_threshold(1, params.pairing_gate_probability);
  const double new_gate = chi_square_quantile_even_dof(2, params.new_landmark_probability);
  // Individual compatibility of every pairing, each sighting's list nearest first.
  std::vector<std::vector<Compatible>> compatible(n);
  for (int i = 0; i < problem.sightings(); ++i) {
    auto& list = compatible[static_cast<std::size_t>(i)];
    for (int j = 0; j < problem.candidates(); ++j) {
      const double d2 = problem.distance2(i, j);
      result.nearest_d2[static_cast<std::size_t>(i)] =
          std::min(result.nearest_d2[static_cast<std::size_t>(i)], d2);
      if (d2 <= gate) list.push_back({j, d2});
    }
    std::stable_sort(list.begin(), list.end(),
                     [](const Compatible& a, const Compatible& b) { return a.d2 < b.d2; });
  }

  if (params.method == AssociationMethod::kNearest) {
    nearest_neighbour(compatible, problem.candidates(), &result);
  } else {
    Jcbb(problem, params, std::move(compatible)).run(&result);
    if (result.budget_exhausted) ++budget_exhaustions;
  }
  for (std::size_t i = 0; i < n; ++i) {
    result.starts_landmark[i] = result.candidate_of_z[i] < 0 && result.nearest_d2[i] > new_gate;
  }
  return result;
}

}  // namespace slamlab

#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>

namespace slamlab {

// One landmark of one FastSLAM particle: its own 2x2 EKF.
struct ParticleLandmark {
  int id = 0;  // the estimator's landmark id
  Eigen::Vector2d mean_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_m2 = Eigen::Matrix2d::Zero();
  int observations = 0;
  int signature = 0;  // the class of the sighting that started it (0: unknown)
  // Existence (pruning): scans that predicted it in view with nothing paired, and
  // whether it was removed for that. A removed landmark stays as a tombstone, so that slots
  // stay stable; only FastSLAM's readers skip it.
  int unseen_in_view = 0;
  bool removed = false;
  // Tentative (setup.provisional): in the map from its first sighting, but not yet
  // confirmed, so not shown as mapped; one that expires unconfirmed becomes a tombstone with
  // this still set (expired, not pruned).
  bool tentative = false;
};

// A persistent (immutable, structurally shared) array of landmarks indexed by slot 0..n-1:
// a complete binary tree of height ceil(log2 capacity) whose leaves hold the landmarks
// (Montemerlo et al., "FastSLAM: A factored solution to the simultaneous localization and
// mapping problem", AAAI 2002, section 4). A copy shares the whole tree (one pointer); a
// write copies the root-to-leaf path only, O(log n), so particles that descend from the same
// ancestor share every landmark neither has changed since. Nodes are immutable and only point
// down, so reference counting frees them without cycles.
class LandmarkTree {
 public:
  LandmarkTree() = default;

  int size() const { return size_; }
  // The landmark at slot (0 <= slot < size()), O(log n).
  const ParticleLandmark& at(int slot) const;
  // Replaces the landmark at slot, copying the path to it, O(log n).
  void set(int slot, const ParticleLandmark& landmark);
  // Appends at slot size(), O(log n) (the tree grows by one level when full).
  void push_back(const ParticleLandmark& landmark);

  // Calls visit(slot, landmark) for every slot in order, O(n).
  template <typename Visit>
  void for_each(Visit&& visit) const {
    if (root_) visit_node(root_.get(), height_, 0, visit);
  }

  // Tree nodes alive in the whole process, for tests of the sharing (every tree counts).
  static std::int64_t live_nodes();

  struct Node;  // internal nodes use the children, leaves the landmark

 private:
  template <typename Visit>
  void visit_node(const Node* node, int levels, int first_slot, Visit& visit) const;

  std::shared_ptr<const Node> root_;
  int size_ = 0;
  int height_ = 0;  // capacity 2^height_ leaves
};

struct LandmarkTree::Node {
  std::shared_ptr<const Node> child[2];
  ParticleLandmark landmark;

  Node();
  Node(const Node& other);
  Node& operator=(const Node&) = delete;
  ~Node();
};

template <typename Visit>
void LandmarkTree::visit_node(const Node* node, int levels, int first_slot, Visit& visit) const {
  if (first_slot >= size_) return;
  if (levels == 0) {
    visit(first_slot, node->landmark);
    return;
  }
  for (int bit = 0; bit < 2; ++bit) {
    if (node->child[bit]) {
      visit_node(node->child[bit].get(), levels - 1, first_slot + (bit << (levels - 1)), visit);
    }
  }
}

}  // namespace slamlab

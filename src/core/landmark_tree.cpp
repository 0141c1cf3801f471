#include "core/landmark_tree.hpp"

#include <atomic>
#include <cassert>

namespace slamlab {

namespace {
std::atomic<std::int64_t> g_live_nodes{0};
}  // namespace

LandmarkTree::Node::Node() { g_live_nodes.fetch_add(1, std::memory_order_relaxed); }
LandmarkTree::Node::Node(const Node& other)
    : child{other.child[0], other.child[1]}, landmark(other.landmark) {
  g_live_nodes.fetch_add(1, std::memory_order_relaxed);
}
LandmarkTree::Node::~Node() { g_live_nodes.fetch_sub(1, std::memory_order_relaxed); }

namespace {

using NodePtr = std::shared_ptr<const LandmarkTree::Node>;

// A copy of `node` (or a fresh node where there is none) with the leaf of `slot` replaced;
// `levels` levels lie below `node`.
NodePtr with_leaf(const NodePtr& node, int levels, int slot, const ParticleLandmark& landmark) {
  auto copy =
      node ? std::make_shared<LandmarkTree::Node>(*node) : std::make_shared<LandmarkTree::Node>();
  if (levels == 0) {
    copy->landmark = landmark;
    return copy;
  }
  const int bit = (slot >> (levels - 1)) & 1;
  copy->child[bit] = with_leaf(node ? node->child[bit] : nullptr, levels - 1, slot, landmark);
  return copy;
}

}  // namespace

const ParticleLandmark& LandmarkTree::at(int slot) const {
  assert(slot >= 0 && slot < size_);
  const Node* node = root_.get();
  for (int level = height_; level > 0; --level) node = node->child[(slot >> (level - 1)) & 1].get();
  return node->landmark;
}

void LandmarkTree::set(int slot, const ParticleLandmark& landmark) {
  assert(slot >= 0 && slot < size_);
  root_ = with_leaf(root_, height_, slot, landmark);
}

void LandmarkTree::push_back(const ParticleLandmark& landmark) {
  if (size_ > 0 && size_ == (1 << height_)) {
    // Full: the old tree becomes the left half of one twice as large.
    auto grown = std::make_shared<Node>();
    grown->child[0] = root_;
    root_ = std::move(grown);
    ++height_;
  }
  root_ = with_leaf(root_, height_, size_, landmark);
  ++size_;
}

std::int64_t LandmarkTree::live_nodes() { return g_live_nodes.load(std::memory_order_relaxed); }

}  // namespace slamlab

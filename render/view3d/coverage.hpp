#pragma once

// Where the solids of a 3-D frame lie on screen: their projected boxes rounded out to tiles
// (the resolve and the composite touch only those), and the crop of the picture the solids'
// framebuffer covers.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "render/view3d/mesh.hpp"

namespace slamlab::render::v3d {

// Which parts of the picture the solids may touch: their projected bounding boxes, rounded
// out to 16-pixel tiles and merged into rectangles (runs of tiles, stacked when equal).
struct TileRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

class Coverage {
 public:
  static constexpr int kTile = 16;

  void reset(int width_px, int height_px) {
    width_ = width_px;
    height_ = height_px;
    columns_ = (width_px + kTile - 1) / kTile;
    rows_ = (height_px + kTile - 1) / kTile;
    tiles_.assign(static_cast<std::size_t>(columns_ * rows_), 0);
  }
  void add(const Mesh& mesh, const Eigen::Matrix4f& view_projection) {
    for (std::size_t o = 0; o < mesh.object_starts.size(); ++o) {
      const std::size_t begin = mesh.object_starts[o];
      const std::size_t end =
          o + 1 < mesh.object_starts.size() ? mesh.object_starts[o + 1] : mesh.vertices.size();
      float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
      bool behind = false;
      for (std::size_t i = begin; i < end; ++i) {
        const float* p = mesh.vertices[i].position;
        const Eigen::Vector4f c = view_projection * Eigen::Vector4f(p[0], p[1], p[2], 1.0f);
        if (c.w() <= 1e-6f) {
          behind = true;
          break;
        }
        const float x = 0.5f * (c.x() / c.w() + 1.0f) * static_cast<float>(width_);
        const float y = 0.5f * (1.0f - c.y() / c.w()) * static_cast<float>(height_);
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
      if (behind) {  // a solid reaching behind the camera: anywhere
        x0 = y0 = -1e30f;
        x1 = y1 = 1e30f;
      }
      if (end > begin) mark(x0 - 2, y0 - 2, x1 + 2, y1 + 2);
    }
  }
  // The covered tiles as rectangles in pixels, clipped to the picture.
  void rectangles(std::vector<TileRect>* out) {
    out->clear();
    open_.clear();
    for (int r = 0; r < rows_; ++r) {
      next_open_.clear();
      const int y0 = r * kTile, y1 = std::min(height_, (r + 1) * kTile);
      for (int c = 0; c < columns_;) {
        if (!tiles_[static_cast<std::size_t>(r * columns_ + c)]) {
          ++c;
          continue;
        }
        int e = c;
        while (e < columns_ && tiles_[static_cast<std::size_t>(r * columns_ + e)]) ++e;
        const int x0 = c * kTile, x1 = std::min(width_, e * kTile);
        std::size_t index = out->size();
        for (std::size_t i : open_) {  // the same run in the row above grows down
          if ((*out)[i].x0 == x0 && (*out)[i].x1 == x1) index = i;
        }
        if (index == out->size()) out->push_back({x0, y0, x1, y1});
        (*out)[index].y1 = y1;
        next_open_.push_back(index);
        c = e;
      }
      open_.swap(next_open_);
    }
  }

 private:
  void mark(float x0, float y0, float x1, float y1) {
    if (x1 < 0 || y1 < 0 || x0 >= static_cast<float>(width_) || y0 >= static_cast<float>(height_))
      return;
    const int c0 = std::max(0, static_cast<int>(x0) / kTile),
              c1 = std::min(columns_ - 1, static_cast<int>(std::min(x1, 1e8f)) / kTile);
    const int r0 = std::max(0, static_cast<int>(y0) / kTile),
              r1 = std::min(rows_ - 1, static_cast<int>(std::min(y1, 1e8f)) / kTile);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) tiles_[static_cast<std::size_t>(r * columns_ + c)] = 1;
    }
  }
  int width_ = 0, height_ = 0, columns_ = 0, rows_ = 0;
  std::vector<unsigned char> tiles_;
  std::vector<std::size_t> open_, next_open_;
};

// The solids' part of the picture, rounded out to 128 pixels (so that a few framebuffer
// sizes serve a run) and kept inside it.
struct Crop {
  int x0 = 0, y0 = 0, width_px = 0, height_px = 0;
};
Crop crop_for(const std::vector<TileRect>& rects, int width_px, int height_px);

}  // namespace slamlab::render::v3d

#include "render/view3d/coverage.hpp"

namespace slamlab::render::v3d {

Crop crop_for(const std::vector<TileRect>& rects, int width_px, int height_px) {
  int x0 = width_px, y0 = height_px, x1 = 0, y1 = 0;
  for (const TileRect& r : rects) {
    x0 = std::min(x0, r.x0);
    y0 = std::min(y0, r.y0);
    x1 = std::max(x1, r.x1);
    y1 = std::max(y1, r.y1);
  }
  Crop c;
  c.width_px = std::min(width_px, (x1 - x0 + 127) / 128 * 128);
  c.height_px = std::min(height_px, (y1 - y0 + 127) / 128 * 128);
  c.x0 = std::min(x0, width_px - c.width_px);
  c.y0 = std::min(y0, height_px - c.height_px);
  return c;
}

}  // namespace slamlab::render::v3d

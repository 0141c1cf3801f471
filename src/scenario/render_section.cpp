#include "scenario/scenario_sections.hpp"

#include <limits>

namespace slamlab::scenario_input {
namespace {

const std::vector<std::string> kRenderKeys = {
    "width", "height", "every", "ellipse_sigma", "ellipse_magnification", "view3d"};

}  // namespace

void read_render(const JsonReader& reader, const json& render, RenderSettings* out) {
  reader.check_object(render, "render", kRenderKeys, "an object of render settings");
  if (const json* width = find(render, "width")) {
    out->width_px = reader.integer(*width, "render.width", "an integer from 64 to 8192", 64, 8192);
  }
  if (const json* height = find(render, "height")) {
    out->height_px =
        reader.integer(*height, "render.height", "an integer from 64 to 8192", 64, 8192);
  }
  if (const json* every = find(render, "every")) {
    out->every_steps = reader.integer(*every, "render.every", "an integer >= 0", 0,
                                      std::numeric_limits<int>::max());
  }
  if (const json* sigma = find(render, "ellipse_sigma")) {
    out->ellipse_sigma = reader.number(*sigma, "render.ellipse_sigma", "a number > 0", positive);
  }
  if (const json* magnification = find(render, "ellipse_magnification")) {
    out->ellipse_magnification = reader.number(*magnification, "render.ellipse_magnification",
                                               "a number >= 1", [](double m) { return m >= 1.0; });
  }
  if (const json* view3d = find(render, "view3d")) {
    if (!view3d->is_boolean()) reader.fail("render.view3d", "true or false", *view3d);
    out->view3d = view3d->get<bool>();
  }
}
}  // namespace slamlab::scenario_input

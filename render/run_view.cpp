// The views' common part and the 2-D map view (Cairo).

#include "render/run_view.hpp"

#include <fstream>
#include <sstream>

#include "render/draw_scene.hpp"
#include "render/png_writer.hpp"
#include "render/surfaces.hpp"

namespace slamlab::render {

ViewPainter* RunView::main_painter() {
  if (!main_painter_ && !failed()) {
    std::string error;
    main_painter_ = make_painter(&error);
    if (!main_painter_) fail(error);
  }
  return main_painter_.get();
}

void RunView::fail(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (failed_) return;
  failed_ = true;
  failure_ = reason;
}

bool RunView::failed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

std::string RunView::failure() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failure_;
}

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class MapPainter : public ViewPainter {
 public:
  explicit MapPainter(const FrameSize& size) : size_(size) {}

  Status frame(const Scene& scene, const std::string& path, std::string* player_png,
               std::string* error, const Pixels& pixels) override {
    {
      SurfacePtr image = render_scene_image(scene, size_.width_px, size_.height_px, &paths_);
      if (!write_png(image.get(), path, error)) return Status::kWriteFailed;
      if (pixels) pixels(image.get());
    }
    if (player_png != nullptr) {
      // Smaller files matter more here: they go into the report. Level 6 packs them as
      // small as 9 (within 1%) at a quarter of its time (bench_render, player frames).
      SurfacePtr small =
          render_scene_image(scene, size_.player_width_px, size_.player_height_px, &paths_);
      const std::vector<unsigned char> png = encode_png(small.get(), PngSettings{6, 2});
      player_png->assign(png.begin(), png.end());
    }
    return Status::kOk;
  }

  Status figure(const Scene& scene, const std::string& figures_dir, const std::string& base,
                const std::string& what, ReportImage* image, std::string* error) override {
    const DrawFunction draw = [this, &scene](cairo_t* cr, double w, double h) {
      const FrameLayout layout = frame_layout(w, h);
      draw_scene(cr, scene, layout, frame_view(scene, layout), &paths_);
    };
    const std::string stem = figures_dir + "/" + base;
    if (!save_png(draw, size_.width_px, size_.height_px, stem + ".png", error) ||
        !save_svg(draw, size_.width_px, size_.height_px, stem + ".svg", error) ||
        !save_pdf(draw, size_.width_px, size_.height_px, stem + ".pdf", error)) {
      return Status::kWriteFailed;
    }
    image->caption = "Final state of " + what + " (figures/" + base + ".png, .svg, .pdf)";
    image->svg = read_file(stem + ".svg");
    return Status::kOk;
  }

 private:
  FrameSize size_;
  PathThinner paths_;  // this painter's thread only
};

class MapView : public RunView {
 public:
  explicit MapView(const FrameSize& size)
      : RunView(ViewKind::k2d, {"frames", "", "", "video"}), size_(size) {}
  bool has_comparison_figure() const override { return true; }
  std::unique_ptr<ViewPainter> make_painter(std::string*) const override {
    return std::make_unique<MapPainter>(size_);
  }

 private:
  FrameSize size_;
};

}  // namespace

std::unique_ptr<RunView> make_map_view(const RenderOptions& options) {
  return std::make_unique<MapView>(frame_size(options));
}

}  // namespace slamlab::render

// The 3-D view behind the RunView interface (run_view.hpp): frames3d/, figures/<name>_3d.png.

#include "render/cairo_util.hpp"

#include "io/atomic_file.hpp"
#include "render/png_writer.hpp"
#include "render/run_view.hpp"
#include "render/view3d.hpp"

namespace slamlab::render {

namespace {

// 3-D frames and figures: no filter at deflate level 1 is the fastest and about the smallest
// (measured in bench/README.md, "3-D view": level 9 took 40 ms a small frame, more than
// drawing it, for a 4% smaller file).
const PngSettings k3dFramePng{1, 0};
// The player's frames go into the report, which should stay mailable: level 4 packs them 14%
// smaller than level 1 (61 against 71 KB) for 1.3 ms more a frame.
const PngSettings k3dPlayerPng{4, 0};

class PerspectivePainter : public ViewPainter {
 public:
  PerspectivePainter(std::unique_ptr<View3dRenderer> renderer, const View3dSettings& settings,
                     const FrameSize& size)
      : renderer_(std::move(renderer)), settings_(settings), size_(size) {}

  Status frame(const Scene& scene, const std::string& path, std::string* player_png,
               std::string* error, const Pixels& pixels) override {
    if (!renderer_->render(scene, settings_, size_.width_px, size_.height_px, error))
      return Status::kViewFailed;
    if (!write_png(renderer_->image(), path, error, k3dFramePng)) return Status::kWriteFailed;
    if (pixels) pixels(renderer_->image());
    if (player_png != nullptr) {
      // The player's frame is the full frame scaled down by Cairo: a second GL render at
      // the player's size costs more and looks the same.
      SurfacePtr small = make_image_surface(size_.player_width_px, size_.player_height_px);
      {
        ContextPtr cr = make_context(small.get());
        cairo_scale(cr.get(), static_cast<double>(size_.player_width_px) / size_.width_px,
                    static_cast<double>(size_.player_height_px) / size_.height_px);
        cairo_set_source_surface(cr.get(), renderer_->image(), 0, 0);
        cairo_pattern_set_filter(cairo_get_source(cr.get()), CAIRO_FILTER_GOOD);
        cairo_paint(cr.get());
      }
      cairo_surface_flush(small.get());
      const std::vector<unsigned char> png = encode_png(small.get(), k3dPlayerPng);
      player_png->assign(png.begin(), png.end());
    }
    return Status::kOk;
  }

  Status figure(const Scene& scene, const std::string& figures_dir, const std::string& base,
                const std::string& what, ReportImage* image, std::string* error) override {
    if (!renderer_->render(scene, settings_, size_.width_px, size_.height_px, error))
      return Status::kViewFailed;
    const std::vector<unsigned char> png = encode_png(renderer_->image(), k3dFramePng);
    const std::string file = base + "_3d.png";
    if (!write_file_atomically(
            figures_dir + "/" + file,
            std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), error))
      return Status::kWriteFailed;
    image->caption = "Final state of " + what + " in 3-D (figures/" + file + ")";
    image->png.assign(png.begin(), png.end());
    return Status::kOk;
  }

 private:
  std::unique_ptr<View3dRenderer> renderer_;
  View3dSettings settings_;
  FrameSize size_;
};

class PerspectiveView : public RunView {
 public:
  PerspectiveView(const View3dSettings& settings, const FrameSize& size)
      : RunView(ViewKind::k3d, {"frames3d", "_3d", "3d", "3-D video"}),
        settings_(settings),
        size_(size) {}
  bool has_comparison_figure() const override { return false; }
  std::unique_ptr<ViewPainter> make_painter(std::string* error) const override {
    std::unique_ptr<View3dRenderer> renderer = View3dRenderer::create(error);
    if (!renderer) return nullptr;
    return std::make_unique<PerspectivePainter>(std::move(renderer), settings_, size_);
  }

 private:
  View3dSettings settings_;
  FrameSize size_;
};

}  // namespace

std::unique_ptr<RunView> make_perspective_view(const RunRecord& record,
                                               const RenderOptions& options,
                                               const SceneOptions& scene_options,
                                               ReportView3d* report) {
  CameraMode camera = CameraMode::kFixed;
  parse_camera_mode(options.camera, &camera);  // checked by render_run
  View3dSettings settings =
      view3d_settings(record, scene_options, camera, options.view3d_heading_scale_m_per_rad);
  settings.samples = options.view3d_samples;
  report->heading_scale_m_per_rad = settings.heading_scale_m_per_rad;
  return std::make_unique<PerspectiveView>(settings, frame_size(options));
}

}  // namespace slamlab::render

#include "render/render.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "render/animation.hpp"
#include "render/draw_scene.hpp"
#include "render/plots.hpp"
#include "render/png_writer.hpp"
#include "render/report.hpp"
#include "render/scene.hpp"
#include "render/surfaces.hpp"
#include "render/view3d.hpp"
#include "render/view3d_report.hpp"

#ifndef SLAMLAB_VERSION
#define SLAMLAB_VERSION "unknown"
#endif

namespace slamlab::render {

namespace {

namespace fs = std::filesystem;

std::string now_utc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &utc);
  return text;
}

bool make_dir(const fs::path& dir, std::string* error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    *error = "cannot create directory " + dir.string() + (ec ? ": " + ec.message() : "");
    return false;
  }
  return true;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string frame_name(int number) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", number);
  return name;
}

// Indices (into a frame list of n) for the report's player: evenly spread, ending at the last.
std::vector<std::size_t> player_indices(std::size_t n, int max_frames) {
  std::vector<std::size_t> picked;
  if (n == 0 || max_frames <= 0) return picked;
  const std::size_t every = (n + static_cast<std::size_t>(max_frames) - 1) / static_cast<std::size_t>(max_frames);
  for (std::size_t i = 0; i < n; i += every) picked.push_back(i);
  if (picked.back() != n - 1) picked.push_back(n - 1);
  return picked;
}

class Progress {
 public:
  explicit Progress(const RenderOptions& options) : options_(options) {}
  void operator()(const std::string& stage, int done, int total) {
    if (!options_.progress) return;
    std::lock_guard<std::mutex> lock(mutex_);
    options_.progress(stage, done, total);
  }

 private:
  const RenderOptions& options_;
  std::mutex mutex_;
};

// 3-D frames and the report player's small 3-D frames: no filter at zlib level 1 is the
// fastest and about the smallest (measured in bench/README.md, "3-D view": level 9 took
// 40 ms a small frame, more than drawing it, for a 4% smaller file).
const PngSettings k3dFramePng{1, false, 0};
// The player's frames go into the report, which should stay mailable: level 4 packs them 14%
// smaller than level 1 (61 against 71 KB) for 1.3 ms more a frame.
const PngSettings k3dPlayerPng{4, false, 0};

struct FrameWork {
  int filter = 0;
  int step = 0;
  int number = 0;         // 1-based frame number
  int player_slot = -1;   // index into the report player's frames, or -1
  fs::path path;
  bool view3d = false;    // a frame of the 3-D view
};

// Removes frame_*.png from a directory: old frames beyond this run's count would end up in
// the animation.
void remove_old_frames(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("frame_", 0) == 0 && entry.path().extension() == ".png") fs::remove(entry.path(), ec);
  }
}

}  // namespace

RenderResult render_run(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                        const RenderOptions& options, const std::string& out_dir) {
  RenderResult result;
  auto fail = [&](const std::string& error) {
    result.ok = false;
    result.error = error;
    return result;
  };
  if (options.width_px < 64 || options.height_px < 64) return fail("image size too small (at least 64x64 px)");
  CameraMode camera_mode = CameraMode::kFixed;
  if (options.view3d && !parse_camera_mode(options.camera, &camera_mode)) {
    return fail("camera must be \"fixed\" or \"follow\", not \"" + options.camera + "\"");
  }
  if (options.view3d && (options.view3d_samples < 1 || options.view3d_samples > 64)) {
    return fail("view3d_samples must be 1 to 64");
  }
  const fs::path out(out_dir);
  const fs::path figures = out / "figures";
  std::string error;
  if (!make_dir(out, &error) || !make_dir(figures, &error)) return fail(error);

  Progress progress(options);
  SceneOptions scene_options{options.ellipse_sigma, options.ellipse_magnification};
  const int filter_count = static_cast<int>(record.filters.size());

  ReportInput report;
  report.record = &record;
  report.metrics = &metrics;
  report.filters.resize(record.filters.size());
  report.version = SLAMLAB_VERSION;
  report.date_text = options.date_text.empty() ? now_utc() : options.date_text;
  report.ellipse_sigma = options.ellipse_sigma;
  report.ellipse_magnification = options.ellipse_magnification;
  report.frames_drawn = options.frames;

  // The 3-D view: settings fixed over the run; a failure of OpenGL turns it off (the first
  // reason kept) and everything else is still written.
  View3dReport report3d;
  report3d.requested = options.view3d;
  report3d.camera = options.camera;
  report3d.filters.resize(record.filters.size());
  View3dSettings settings3d;
  if (options.view3d) {
    settings3d = view3d_settings(record, scene_options, camera_mode, options.view3d_heading_scale_m_per_rad);
    settings3d.samples = options.view3d_samples;
    report3d.heading_scale_m_per_rad = settings3d.heading_scale_m_per_rad;
  }
  std::mutex view3d_mutex;
  std::string view3d_error;
  std::atomic<bool> view3d_failed{false};
  auto view3d_fail = [&](const std::string& e) {
    std::lock_guard<std::mutex> lock(view3d_mutex);
    if (!view3d_failed.exchange(true)) view3d_error = e;
  };

  std::unique_ptr<View3dRenderer> main_renderer3d;  // this thread's, made by the frames or the figures

  // ---- Frames: all filters in one work list, spread over the threads.
  std::vector<FrameWork> work;
  std::vector<int> frames_per_filter(record.filters.size(), 0);
  const int player_width = std::max(64, options.report_player_width_px);
  const int player_height = std::max(36, static_cast<int>(std::lround(
                                             static_cast<double>(player_width) * options.height_px / options.width_px)));
  if (options.frames) {
    for (int f = 0; f < filter_count; ++f) {
      const FilterTrack& track = record.filters[static_cast<std::size_t>(f)];
      const fs::path dir = out / "frames" / track.name;
      if (!make_dir(dir, &error)) return fail(error);
      remove_old_frames(dir);
      const fs::path dir3d = out / "frames3d" / track.name;
      if (options.view3d) {
        if (!make_dir(dir3d, &error)) return fail(error);
        remove_old_frames(dir3d);
      }
      const std::vector<int> steps = frame_steps(steps_run(record, track), options.every_steps);
      const std::vector<std::size_t> picked = player_indices(steps.size(), options.report_player_max_frames);
      ReportFilter& rf = report.filters[static_cast<std::size_t>(f)];
      rf.player_frames_png.resize(picked.size());
      View3dReportFilter& rf3d = report3d.filters[static_cast<std::size_t>(f)];
      if (options.view3d) rf3d.player_frames_png.resize(picked.size());
      std::size_t next_pick = 0;
      for (std::size_t i = 0; i < steps.size(); ++i) {
        FrameWork w{f, steps[i], static_cast<int>(i) + 1, -1, dir / frame_name(static_cast<int>(i) + 1)};
        if (next_pick < picked.size() && picked[next_pick] == i) {
          w.player_slot = static_cast<int>(next_pick++);
          rf.player_steps.push_back(steps[i]);
          rf.player_times_s.push_back(static_cast<std::size_t>(steps[i]) < record.t_s.size()
                                          ? record.t_s[static_cast<std::size_t>(steps[i])] : 0.0);
        }
        work.push_back(w);
      }
      if (options.view3d) {
        // The same steps as the 2-D frames, so frame n of both shows the same moment.
        rf3d.player_steps = rf.player_steps;
        rf3d.player_times_s = rf.player_times_s;
        const std::size_t first = work.size() - steps.size();
        for (std::size_t i = 0; i < steps.size(); ++i) {
          FrameWork w = work[first + i];
          w.view3d = true;
          w.path = dir3d / frame_name(w.number);
          work.push_back(w);
        }
      }
      frames_per_filter[static_cast<std::size_t>(f)] = static_cast<int>(steps.size());
    }
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::vector<std::atomic<int>> done(record.filters.size());
    std::vector<std::atomic<int>> done3d(record.filters.size());
    std::mutex error_mutex;
    std::string frame_error;
    // One GL context per thread (a context is current on one thread), made on first use;
    // the calling thread's is kept for the final 3-D figures.
    auto worker = [&](std::unique_ptr<View3dRenderer>& renderer3d) {
      for (std::size_t i = next++; i < work.size() && !failed; i = next++) {
        const FrameWork& w = work[i];
        if (w.view3d) {
          const std::string& name = record.filters[static_cast<std::size_t>(w.filter)].name;
          std::string e;
          if (!renderer3d && !view3d_failed) {
            renderer3d = View3dRenderer::create(&e);
            if (!renderer3d) view3d_fail(e);
          }
          if (!view3d_failed) {
            const Scene3d scene3d = frame_scene3d(record, w.filter, w.step, scene_options);
            if (!renderer3d->render(scene3d, settings3d, options.width_px, options.height_px, &e)) {
              view3d_fail(e);
            } else if (!write_png(renderer3d->image(), w.path.string(), &e, k3dFramePng)) {
              std::lock_guard<std::mutex> lock(error_mutex);
              if (!failed.exchange(true)) frame_error = e;
              return;
            } else if (w.player_slot >= 0) {
              // The player's frame is the full frame scaled down by Cairo: a second GL
              // render at the player's size costs more and looks the same.
              SurfacePtr small = make_image_surface(player_width, player_height);
              {
                ContextPtr cr = make_context(small.get());
                cairo_scale(cr.get(), static_cast<double>(player_width) / options.width_px,
                            static_cast<double>(player_height) / options.height_px);
                cairo_set_source_surface(cr.get(), renderer3d->image(), 0, 0);
                cairo_pattern_set_filter(cairo_get_source(cr.get()), CAIRO_FILTER_GOOD);
                cairo_paint(cr.get());
              }
              cairo_surface_flush(small.get());
              const std::vector<unsigned char> png = encode_png(small.get(), k3dPlayerPng);
              report3d.filters[static_cast<std::size_t>(w.filter)].player_frames_png[static_cast<std::size_t>(w.player_slot)] =
                  std::string(png.begin(), png.end());
            }
          }
          progress("frames3d " + name, ++done3d[static_cast<std::size_t>(w.filter)],
                   frames_per_filter[static_cast<std::size_t>(w.filter)]);
          continue;
        }
        const Scene scene = frame_scene(record, w.filter, w.step, scene_options);
        std::string e;
        {
          SurfacePtr image = render_scene_image(scene, options.width_px, options.height_px);
          if (!write_png(image.get(), w.path.string(), &e)) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!failed.exchange(true)) frame_error = e;
            return;
          }
        }
        if (w.player_slot >= 0) {
          SurfacePtr small = render_scene_image(scene, player_width, player_height);
          // Smaller files matter more than speed here: they go into the report.
          report.filters[static_cast<std::size_t>(w.filter)].player_frames_png[static_cast<std::size_t>(w.player_slot)] =
              [&] {
                const std::vector<unsigned char> png = encode_png(small.get(), PngSettings{9, false, 2});
                return std::string(png.begin(), png.end());
              }();
        }
        const int filter_done = ++done[static_cast<std::size_t>(w.filter)];
        progress("frames " + record.filters[static_cast<std::size_t>(w.filter)].name, filter_done,
                 frames_per_filter[static_cast<std::size_t>(w.filter)]);
      }
    };
    const int threads = std::clamp(options.jobs, 1, 64);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) {
      pool.emplace_back([&worker] {
        std::unique_ptr<View3dRenderer> renderer3d;
        worker(renderer3d);
      });
    }
    worker(main_renderer3d);
    for (std::thread& t : pool) t.join();
    if (failed) return fail(frame_error);
  }

  // ---- Final figures: PNG, SVG, PDF.
  const int figure_total = filter_count + (filter_count > 1 ? 1 : 0);
  int figures_done = 0;
  auto write_figure = [&](const std::vector<int>& filters, const std::string& base, ReportImage* image) {
    const Scene scene = final_scene(record, filters, scene_options);
    const DrawFunction draw = [&scene](cairo_t* cr, double w, double h) {
      const FrameLayout layout = frame_layout(w, h);
      draw_scene(cr, scene, layout, frame_view(scene, layout));
    };
    const fs::path stem = figures / base;
    if (!save_png(draw, options.width_px, options.height_px, stem.string() + ".png", &error) ||
        !save_svg(draw, options.width_px, options.height_px, stem.string() + ".svg", &error) ||
        !save_pdf(draw, options.width_px, options.height_px, stem.string() + ".pdf", &error)) {
      return false;
    }
    image->svg = read_file(stem.string() + ".svg");
    progress("figures", ++figures_done, figure_total);
    return true;
  };
  for (int f = 0; f < filter_count; ++f) {
    ReportImage& image = report.filters[static_cast<std::size_t>(f)].figure;
    image.caption = "Final state of " + record.filters[static_cast<std::size_t>(f)].name + " (figures/" +
                    record.filters[static_cast<std::size_t>(f)].name + ".png, .svg, .pdf)";
    if (!write_figure({f}, record.filters[static_cast<std::size_t>(f)].name, &image)) return fail(error);
  }
  std::vector<int> all(static_cast<std::size_t>(filter_count));
  for (int f = 0; f < filter_count; ++f) all[static_cast<std::size_t>(f)] = f;
  if (filter_count > 1) {
    ReportImage image;
    image.caption = "Final state of all filters (figures/comparison.png, .svg, .pdf)";
    if (!write_figure(all, "comparison", &image)) return fail(error);
    report.comparison.push_back(image);
  }

  // ---- Final 3-D figures: figures/<filter>_3d.png.
  if (options.view3d && !view3d_failed) {
    std::string e;
    std::unique_ptr<View3dRenderer> renderer3d = std::move(main_renderer3d);
    if (!renderer3d) renderer3d = View3dRenderer::create(&e);
    if (!renderer3d) view3d_fail(e);
    for (int f = 0; f < filter_count && !view3d_failed; ++f) {
      const std::string& name = record.filters[static_cast<std::size_t>(f)].name;
      const Scene3d scene3d = final_scene3d(record, {f}, scene_options);
      if (!renderer3d->render(scene3d, settings3d, options.width_px, options.height_px, &e)) {
        view3d_fail(e);
        break;
      }
      const std::vector<unsigned char> png = encode_png(renderer3d->image(), k3dFramePng);
      const fs::path path = figures / (name + "_3d.png");
      if (!write_file_atomic(path.string(), png, &error)) return fail(error);
      ReportImage& image = report3d.filters[static_cast<std::size_t>(f)].figure;
      image.caption = "Final state of " + name + " in 3-D (figures/" + name + "_3d.png)";
      image.png.assign(png.begin(), png.end());
      progress("figures3d", f + 1, filter_count);
    }
  }

  // ---- Plots: PNG and SVG of each page.
  auto write_plot = [&](const PlotPage& page, const std::string& base, int height_px, ReportImage* image) {
    const DrawFunction draw = [&page](cairo_t* cr, double w, double h) { draw_page(cr, page, w, h); };
    const fs::path stem = figures / base;
    const int width_px = 1200;
    if (!save_png(draw, width_px, height_px, stem.string() + ".png", &error) ||
        !save_svg(draw, width_px, height_px, stem.string() + ".svg", &error)) {
      return false;
    }
    image->svg = read_file(stem.string() + ".svg");
    return true;
  };
  auto metrics_for = [&](const std::vector<int>& filters) {
    std::vector<const FilterMetrics*> m;
    for (int f : filters) m.push_back(find_metrics(metrics, record.filters[static_cast<std::size_t>(f)].name));
    return m;
  };
  const bool truth = record.has_truth && !record.true_pose.empty();
  const bool slam = record.mode == "slam";
  const int plot_total = (filter_count + (filter_count > 1 ? 1 : 0)) * ((truth ? 1 : 0) + 1 + (slam ? 1 : 0));
  int plots_done = 0;
  auto plot_set = [&](const std::vector<int>& filters, const std::string& suffix, std::vector<ReportImage>* images) {
    const std::string what = filters.size() > 1 ? "all filters" : record.filters[static_cast<std::size_t>(filters[0])].name;
    if (truth) {
      ReportImage image{"Pose error of " + what + " against time, with the \u00b13\u03c3 envelope (figures/errors_" + suffix + ".png)", "", ""};
      if (!write_plot(error_page(record, filters), "errors_" + suffix, 900, &image)) return false;
      images->push_back(image);
      progress("plots", ++plots_done, plot_total);
    }
    ReportImage nees{"Pose NEES of " + what + " against time, with the 95% chi-square band for 3 dof (figures/nees_" + suffix + ".png)", "", ""};
    if (!write_plot(nees_page(record, filters, metrics_for(filters)), "nees_" + suffix, 520, &nees)) return false;
    images->push_back(nees);
    progress("plots", ++plots_done, plot_total);
    if (slam) {
      ReportImage lm{"Final landmark error of " + what + " against the time the landmark was first seen (figures/landmarks_" + suffix + ".png)", "", ""};
      if (!write_plot(landmark_page(record, filters, metrics_for(filters)), "landmarks_" + suffix, 520, &lm)) return false;
      images->push_back(lm);
      progress("plots", ++plots_done, plot_total);
    }
    return true;
  };
  for (int f = 0; f < filter_count; ++f) {
    if (!plot_set({f}, record.filters[static_cast<std::size_t>(f)].name, &report.filters[static_cast<std::size_t>(f)].plots)) {
      return fail(error);
    }
  }
  if (filter_count > 1 && !plot_set(all, "comparison", &report.comparison)) return fail(error);

  // ---- Animation.
  if (options.frames && options.animation && filter_count > 0) {
    const std::string ffmpeg = options.ffmpeg_path == "none" ? std::string()
                               : find_executable(options.ffmpeg_path.empty() ? "ffmpeg" : options.ffmpeg_path);
    if (ffmpeg.empty()) {
      result.notes.push_back("ffmpeg not found: no animation (the PNG frames are written)");
      for (ReportFilter& rf : report.filters) rf.video_note = "No video: ffmpeg was not found when this report was made.";
    } else {
      for (int f = 0; f < filter_count; ++f) {
        const std::string& name = record.filters[static_cast<std::size_t>(f)].name;
        ReportFilter& rf = report.filters[static_cast<std::size_t>(f)];
        if (frames_per_filter[static_cast<std::size_t>(f)] == 0) continue;
        AnimationJob job{ffmpeg, (out / "frames" / name / "frame_%06d.png").string(), options.animation_fps,
                         std::max(1, options.jobs)};
        const fs::path mp4 = out / ("animation_" + name + ".mp4");
        const fs::path gif = out / ("animation_" + name + ".gif");
        progress("animation " + name, 0, 2);
        std::string e;
        if (!encode_mp4(job, mp4.string(), &e)) {
          result.notes.push_back(e);
          rf.video_note = "No video: " + e;
          continue;
        }
        progress("animation " + name, 1, 2);
        if (!encode_gif(job, gif.string(), &e)) result.notes.push_back(e);
        progress("animation " + name, 2, 2);
        std::error_code ec;
        const auto size = fs::file_size(mp4, ec);
        if (!ec && static_cast<long>(size) <= options.report_video_limit_bytes) {
          rf.video_mp4 = read_file(mp4);
          rf.video_note = "Video: animation_" + name + ".mp4 (" + std::to_string(size / 1024) + " KiB), also as animation_" + name + ".gif.";
        } else {
          rf.video_note = "The video animation_" + name + ".mp4 (" + std::to_string(size / 1024) +
                          " KiB) is larger than the report's limit of " +
                          std::to_string(options.report_video_limit_bytes / 1024) +
                          " KiB and is not embedded; it lies beside this report.";
        }
      }
    }
  }

  // ---- 3-D animation, from frames3d/<filter>/.
  if (options.view3d && !view3d_failed && options.frames && options.animation && filter_count > 0) {
    const std::string ffmpeg = options.ffmpeg_path == "none" ? std::string()
                               : find_executable(options.ffmpeg_path.empty() ? "ffmpeg" : options.ffmpeg_path);
    for (int f = 0; f < filter_count; ++f) {
      const std::string& name = record.filters[static_cast<std::size_t>(f)].name;
      View3dReportFilter& rf = report3d.filters[static_cast<std::size_t>(f)];
      if (ffmpeg.empty()) {
        rf.video_note = "No 3-D video: ffmpeg was not found when this report was made.";
        continue;
      }
      if (frames_per_filter[static_cast<std::size_t>(f)] == 0) continue;
      AnimationJob job{ffmpeg, (out / "frames3d" / name / "frame_%06d.png").string(), options.animation_fps,
                       std::max(1, options.jobs)};
      const fs::path mp4 = out / ("animation_" + name + "_3d.mp4");
      const fs::path gif = out / ("animation_" + name + "_3d.gif");
      progress("animation3d " + name, 0, 2);
      std::string e;
      if (!encode_mp4(job, mp4.string(), &e)) {
        result.notes.push_back(e);
        rf.video_note = "No 3-D video: " + e;
        continue;
      }
      progress("animation3d " + name, 1, 2);
      if (!encode_gif(job, gif.string(), &e)) result.notes.push_back(e);
      progress("animation3d " + name, 2, 2);
      std::error_code ec;
      const auto size = fs::file_size(mp4, ec);
      if (!ec && static_cast<long>(size) <= options.report_video_limit_bytes) {
        rf.video_mp4 = read_file(mp4);
        rf.video_note = "Video: animation_" + name + "_3d.mp4 (" + std::to_string(size / 1024) + " KiB), also as animation_" +
                        name + "_3d.gif.";
      } else {
        rf.video_note = "The video animation_" + name + "_3d.mp4 (" + std::to_string(size / 1024) +
                        " KiB) is larger than the report's limit and is not embedded; it lies beside this report.";
      }
    }
  }
  if (view3d_failed) {
    report3d.unavailable = view3d_error;
    result.notes.push_back("3-D view not drawn: " + view3d_error);
  }

  // ---- Report, written last and atomically.
  report.notes = result.notes;
  progress("report", 0, 1);
  if (!write_file_atomic((out / "report.html").string(), report_html(report, report3d), &error)) return fail(error);
  progress("report", 1, 1);
  if (view3d_failed) {
    // Everything else is written; the caller still learns that the 3-D view is missing.
    result.ok = false;
    result.error = "3-D view: " + view3d_error;
  }
  return result;
}

}  // namespace slamlab::render

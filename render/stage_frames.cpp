// The frames stage: every view's frames of every estimator in one work list, spread over
// the threads.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <thread>

#include "render/stages.hpp"

namespace slamlab::render {

namespace {

namespace fs = std::filesystem;

std::string frame_name(int number) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", number);
  return name;
}

// Indices (into a frame list of n) for the report's player: evenly spread, ending at the last.
std::vector<std::size_t> player_indices(std::size_t n, int max_frames) {
  std::vector<std::size_t> picked;
  if (n == 0 || max_frames <= 0) return picked;
  const std::size_t every =
      (n + static_cast<std::size_t>(max_frames) - 1) / static_cast<std::size_t>(max_frames);
  for (std::size_t i = 0; i < n; i += every) picked.push_back(i);
  if (picked.back() != n - 1) picked.push_back(n - 1);
  return picked;
}

// Removes frame_*.png from a directory: old frames beyond this run's count would end up in
// the animation.
void remove_old_frames(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("frame_", 0) == 0 && entry.path().extension() == ".png")
      fs::remove(entry.path(), ec);
  }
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

struct FrameWork {
  std::size_t view = 0;
  int estimator = 0;
  std::size_t index = 0;  // in its sequence
  int step = 0;
  int player_slot = -1;  // index into the report player's frames, or -1
  fs::path path;
};

}  // namespace

FrameSize frame_size(const RenderOptions& options) {
  FrameSize size;
  size.width_px = options.width_px;
  size.height_px = options.height_px;
  size.player_width_px = std::max(64, options.report_player_width_px);
  size.player_height_px =
      std::max(36, static_cast<int>(std::lround(static_cast<double>(size.player_width_px) *
                                                options.height_px / options.width_px)));
  return size;
}

bool render_frames(const RunRecord& record, const RenderOptions& options,
                   const SceneOptions& scene_options, const fs::path& out,
                   const std::vector<std::unique_ptr<RunView>>& views, Progress& progress,
                   FrameFiles* frames, ReportInput* report, std::string* error,
                   const FramesComplete& complete, const FramePixels& pixels) {
  const std::size_t estimator_count = record.filters.size();
  frames->assign(views.size(), std::vector<std::vector<fs::path>>(estimator_count));
  std::vector<FrameWork> work;
  for (std::size_t f = 0; f < estimator_count; ++f) {
    const FilterTrack& track = record.filters[f];
    const std::vector<int> steps = frame_steps(steps_run(record, track), options.every_steps);
    const std::vector<std::size_t> picked =
        player_indices(steps.size(), options.report_player_max_frames);
    // Every view draws the same steps, so frame n of each shows the same moment.
    std::vector<int> player_steps;
    std::vector<double> player_times_s;
    for (std::size_t i : picked) {
      const auto step = static_cast<std::size_t>(steps[i]);
      player_steps.push_back(steps[i]);
      player_times_s.push_back(step < record.t_s.size() ? record.t_s[step] : 0.0);
    }
    for (std::size_t v = 0; v < views.size(); ++v) {
      const fs::path dir = out / views[v]->names().frames_dir / track.name;
      if (!make_dir(dir, error)) return false;
      remove_old_frames(dir);
      ReportView& rv = report->filters[f].view(views[v]->kind());
      rv.player_frames_png.resize(picked.size());
      rv.player_steps = player_steps;
      rv.player_times_s = player_times_s;
      std::size_t next_pick = 0;
      for (std::size_t i = 0; i < steps.size(); ++i) {
        FrameWork w{
            v, static_cast<int>(f), i, steps[i], -1, dir / frame_name(static_cast<int>(i) + 1)};
        if (next_pick < picked.size() && picked[next_pick] == i)
          w.player_slot = static_cast<int>(next_pick++);
        (*frames)[v][f].push_back(w.path);
        work.push_back(w);
      }
    }
  }

  // Read by every thread, computed once: it spans the whole record.
  const WorldBounds workspace = run_workspace(record);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::atomic<int>> done(views.size() * estimator_count);
  std::mutex error_mutex;
  // One painter per view and thread, made on first use; the calling thread's are the
  // views' own, kept for the figures.
  auto worker = [&](bool main_thread) {
    std::vector<std::unique_ptr<ViewPainter>> own(views.size());
    for (std::size_t i = next++; i < work.size() && !failed; i = next++) {
      const FrameWork& w = work[i];
      RunView& view = *views[w.view];
      const auto f = static_cast<std::size_t>(w.estimator);
      // Every frame goes to pixels exactly once, drawn or not (its consumer waits for them in
      // order).
      bool given = false;
      ViewPainter::Pixels give;
      if (pixels) {
        give = [&](cairo_surface_t* image) {
          given = true;
          pixels(w.view, f, w.index, image);
        };
      }
      struct GiveOnce {
        const FramePixels& pixels;
        const FrameWork& w;
        std::size_t f;
        bool& given;
        ~GiveOnce() {
          if (pixels && !given) pixels(w.view, f, w.index, nullptr);
        }
      } give_once{pixels, w, f, given};
      if (!view.failed()) {
        ViewPainter* painter = nullptr;
        std::string e;
        if (main_thread) {
          painter = view.main_painter();
        } else {
          if (!own[w.view]) own[w.view] = view.make_painter(&e);
          if (!own[w.view]) view.fail(e);
          painter = own[w.view].get();
        }
        if (painter != nullptr) {
          const Scene scene = frame_scene(record, w.estimator, w.step, scene_options, workspace);
          std::string* player =
              w.player_slot >= 0 ? &report->filters[f]
                                        .view(view.kind())
                                        .player_frames_png[static_cast<std::size_t>(w.player_slot)]
                                 : nullptr;
          const ViewPainter::Status status =
              painter->frame(scene, w.path.string(), player, &e, give);
          if (status == ViewPainter::Status::kViewFailed) view.fail(e);
          if (status == ViewPainter::Status::kWriteFailed) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!failed.exchange(true)) *error = e;
            return;
          }
        }
      }
      const int total = static_cast<int>((*frames)[w.view][f].size());
      const int finished = ++done[w.view * estimator_count + f];
      progress("frames" + view.names().stage_suffix + " " + record.filters[f].name, finished,
               total);
      if (finished == total && complete) complete(w.view, f);
    }
  };
  const int threads = std::clamp(options.jobs, 1, 64);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back([&worker] { worker(false); });
  worker(true);
  for (std::thread& t : pool) t.join();
  return !failed;
}

}  // namespace slamlab::render

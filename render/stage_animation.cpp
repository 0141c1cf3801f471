// The animation stage: the frames of each view and estimator to mp4 and gif by ffmpeg, one
// process per sequence, fed the frames from memory while they are drawn (or, for a
// sequence that got none, reading the PNG files once they are all written).

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "render/animation.hpp"
#include "render/png_writer.hpp"
#include "render/stages.hpp"

namespace slamlab::render {

namespace fs = std::filesystem;

namespace {

// Frames drawn ahead of the next one ffmpeg needs that are held in memory (2.8 MB each at
// 1280x720) before the threads drawing them wait.
constexpr std::size_t kHeldFrames = 4;

}  // namespace

struct Animations::Sequence {
  AnimationProcess process;
  bool attempted = false;
  std::string start_error;
  // Fed from memory: the next frame index ffmpeg needs, the frames drawn ahead of it (copied),
  // and whether a frame is missing or ffmpeg stopped reading (the video is then not kept).
  std::mutex feed_mutex;
  std::condition_variable room;
  bool fed = false;
  std::size_t next = 0;
  std::map<std::size_t, std::vector<unsigned char>> held;
  bool broken = false;
};

Animations::Animations(const RunRecord& record, const RenderOptions& options, fs::path out,
                       const std::vector<std::unique_ptr<RunView>>& views, const FrameFiles& frames)
    : record_(record), options_(options), out_(std::move(out)), views_(views), frames_(frames) {
  if (options.ffmpeg_path != "none")
    ffmpeg_ = find_executable(options.ffmpeg_path.empty() ? "ffmpeg" : options.ffmpeg_path);
  for (std::size_t i = 0; i < views.size() * record.filters.size(); ++i)
    sequences_.push_back(std::make_unique<Sequence>());
}

// A sequence still running (a failed run) is stopped by its process's destructor.
Animations::~Animations() = default;

void Animations::start(std::size_t v, std::size_t f) {
  if (ffmpeg_.empty() || !options_.animation || views_[v]->failed()) return;
  const std::vector<fs::path>& files = frames_[v][f];
  if (files.empty()) return;
  const ViewNames& names = views_[v]->names();
  const std::string base = "animation_" + record_.filters[f].name + names.file_suffix;
  // The frames are numbered from 1 without gaps (the frames stage names them so). Two
  // sequences may run at once, and the frames stage goes on beside them: the jobs are
  // shared.
  AnimationJob job{ffmpeg_,
                   (files.front().parent_path() / "frame_%06d.png").string(),
                   options_.animation_fps,
                   std::max(1, options_.jobs),
                   options_.width_px,
                   options_.height_px};
  std::lock_guard<std::mutex> lock(mutex_);
  Sequence& s = *sequences_[v * record_.filters.size() + f];
  if (s.attempted) return;
  s.attempted = true;
  s.process.start(job, (out_ / (base + ".mp4")).string(), (out_ / (base + ".gif")).string(),
                  &s.start_error);
}

void Animations::frame(std::size_t v, std::size_t f, std::size_t index, cairo_surface_t* image) {
  const std::size_t total = frames_[v][f].size();
  Sequence& s = *sequences_[v * record_.filters.size() + f];
  std::unique_lock<std::mutex> lock(s.feed_mutex);
  if (!s.fed) {
    s.fed = true;
    std::lock_guard<std::mutex> start_lock(mutex_);
    if (ffmpeg_.empty() || !options_.animation || views_[v]->failed() || s.attempted) {
      s.broken = true;
    } else {
      s.attempted = true;
      const ViewNames& names = views_[v]->names();
      const std::string base = "animation_" + record_.filters[f].name + names.file_suffix;
      AnimationJob job{ffmpeg_,
                       "",
                       options_.animation_fps,
                       std::max(1, options_.jobs),
                       options_.width_px,
                       options_.height_px};
      if (!s.process.start(job, (out_ / (base + ".mp4")).string(),
                           (out_ / (base + ".gif")).string(), &s.start_error))
        s.broken = true;
    }
  }
  s.room.wait(lock, [&] { return s.broken || index == s.next || s.held.size() < kHeldFrames; });
  if (image == nullptr) s.broken = true;
  if (s.broken) {
    s.held.clear();
    s.process.close_input();
    s.room.notify_all();
    return;
  }
  if (index != s.next) {
    if (!pack_rgb(image, &s.held[index])) {  // no pixels: as a frame missing
      s.broken = true;
      s.held.clear();
      s.process.close_input();
      s.room.notify_all();
    }
    return;
  }
  // This frame is the next: written by this thread, then every held one that follows. Only
  // the thread holding the next index writes, so the writes need no lock.
  lock.unlock();
  bool ok = s.process.write_frame(image);
  lock.lock();
  while (true) {
    if (!ok) s.broken = true;
    ++s.next;
    s.room.notify_all();
    if (s.broken) {
      s.held.clear();
      s.process.close_input();
      return;
    }
    if (s.next == total) {
      s.process.close_input();  // ffmpeg sees the end
      return;
    }
    auto held = s.held.find(s.next);
    if (held == s.held.end()) return;
    std::vector<unsigned char> pixels = std::move(held->second);
    s.held.erase(held);
    lock.unlock();
    ok = s.process.write_pixels(pixels.data(), pixels.size());
    lock.lock();
  }
}

void Animations::finish(Progress& progress, ReportInput* report, std::vector<std::string>* notes) {
  if (ffmpeg_.empty())
    notes->push_back("ffmpeg not found: no animation (the PNG frames are written)");
  for (std::size_t v = 0; v < views_.size(); ++v) {
    const RunView& view = *views_[v];
    if (view.failed()) continue;  // its sequences' processes stop with this object
    const ViewNames& names = view.names();
    for (std::size_t f = 0; f < record_.filters.size(); ++f) {
      const std::string& name = record_.filters[f].name;
      ReportView& rv = report->filters[f].view(view.kind());
      if (ffmpeg_.empty()) {
        rv.video_note =
            "No " + names.video_word + ": ffmpeg was not found when this report was made.";
        continue;
      }
      if (frames_[v][f].empty()) continue;
      start(v, f);  // when the frames stage did not (it always does when it succeeds)
      Sequence& s = *sequences_[v * record_.filters.size() + f];
      const std::string base = "animation_" + name + names.file_suffix;
      const std::string stage = "animation" + names.stage_suffix + " " + name;
      progress(stage, 0, 1);
      std::string e = s.start_error;
      // Fed from memory with a frame missing (or ffmpeg stopped reading): not kept.
      bool complete = true;
      {
        std::lock_guard<std::mutex> feed_lock(s.feed_mutex);
        complete = !s.fed || (!s.broken && s.next == frames_[v][f].size());
      }
      bool made = s.process.started() && s.process.finish(&e, complete);
      if (!made && e.empty()) e = "frames missing from " + (out_ / (base + ".mp4")).string();
      if (!made) {
        notes->push_back(e);
        rv.video_note = "No " + names.video_word + ": " + e;
        progress(stage, 1, 1);
        continue;
      }
      progress(stage, 1, 1);
      const fs::path mp4 = out_ / (base + ".mp4");
      std::error_code ec;
      const auto size = fs::file_size(mp4, ec);
      if (!ec && static_cast<long>(size) <= options_.report_video_limit_bytes) {
        std::ifstream in(mp4, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        rv.video_mp4 = bytes.str();
        rv.video_note = "Video: " + base + ".mp4 (" + std::to_string(size / 1024) +
                        " KiB), also as " + base + ".gif.";
      } else {
        rv.video_note = "The video " + base + ".mp4 (" + std::to_string(size / 1024) +
                        " KiB) is larger than the report's limit of " +
                        std::to_string(options_.report_video_limit_bytes / 1024) +
                        " KiB and is not embedded; it lies beside this report.";
      }
    }
  }
}

}  // namespace slamlab::render

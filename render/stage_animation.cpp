// The animation stage: the frames of each view and estimator to mp4 and gif by ffmpeg.

#include <algorithm>
#include <fstream>
#include <sstream>

#include "render/animation.hpp"
#include "render/stages.hpp"

namespace slamlab::render {

namespace fs = std::filesystem;

void render_animations(const RunRecord& record, const RenderOptions& options, const fs::path& out,
                       const std::vector<std::unique_ptr<RunView>>& views, const FrameFiles& frames,
                       Progress& progress, ReportInput* report, std::vector<std::string>* notes) {
  const std::string ffmpeg =
      options.ffmpeg_path == "none"
          ? std::string()
          : find_executable(options.ffmpeg_path.empty() ? "ffmpeg" : options.ffmpeg_path);
  if (ffmpeg.empty())
    notes->push_back("ffmpeg not found: no animation (the PNG frames are written)");
  for (std::size_t v = 0; v < views.size(); ++v) {
    const RunView& view = *views[v];
    if (view.failed()) continue;
    const ViewNames& names = view.names();
    for (std::size_t f = 0; f < record.filters.size(); ++f) {
      const std::string& name = record.filters[f].name;
      ReportView& rv = report->filters[f].view(view.kind());
      if (ffmpeg.empty()) {
        rv.video_note =
            "No " + names.video_word + ": ffmpeg was not found when this report was made.";
        continue;
      }
      const std::vector<fs::path>& files = frames[v][f];
      if (files.empty()) continue;
      // The frames are numbered from 1 without gaps (the frames stage names them so).
      AnimationJob job{ffmpeg, (files.front().parent_path() / "frame_%06d.png").string(),
                       options.animation_fps, std::max(1, options.jobs)};
      const std::string base = "animation_" + name + names.file_suffix;
      const fs::path mp4 = out / (base + ".mp4");
      const fs::path gif = out / (base + ".gif");
      const std::string stage = "animation" + names.stage_suffix + " " + name;
      progress(stage, 0, 2);
      std::string e;
      if (!encode_mp4(job, mp4.string(), &e)) {
        notes->push_back(e);
        rv.video_note = "No " + names.video_word + ": " + e;
        continue;
      }
      progress(stage, 1, 2);
      if (!encode_gif(job, gif.string(), &e)) notes->push_back(e);
      progress(stage, 2, 2);
      std::error_code ec;
      const auto size = fs::file_size(mp4, ec);
      if (!ec && static_cast<long>(size) <= options.report_video_limit_bytes) {
        std::ifstream in(mp4, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        rv.video_mp4 = bytes.str();
        rv.video_note = "Video: " + base + ".mp4 (" + std::to_string(size / 1024) +
                        " KiB), also as " + base + ".gif.";
      } else {
        rv.video_note = "The video " + base + ".mp4 (" + std::to_string(size / 1024) +
                        " KiB) is larger than the report's limit of " +
                        std::to_string(options.report_video_limit_bytes / 1024) +
                        " KiB and is not embedded; it lies beside this report.";
      }
    }
  }
}

}  // namespace slamlab::render

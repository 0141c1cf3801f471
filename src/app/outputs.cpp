#include "app/outputs.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <ostream>
#include <stdexcept>

#include "app/commands.hpp"
#include "io/atomic_file.hpp"
#include "io/input_checks.hpp"
#include "render/render.hpp"
#include "results/record_io.hpp"
#include "results/results.hpp"

namespace slamlab {

namespace fs = std::filesystem;

namespace {
constexpr int kAutomaticFrames = 200;

std::string staging_prefix(const fs::path& out) {
  return "." + out.filename().string() + ".staging-";
}

// Staging folders of out left by commands that were killed (their process is gone).
void remove_abandoned_staging(const fs::path& out) {
  const std::string prefix = staging_prefix(out);
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    char* end = nullptr;
    const long pid = std::strtol(pid_text.c_str(), &end, 10);
    if (pid_text.empty() || pid <= 0 || (*end != '\0' && std::strcmp(end, ".previous") != 0))
      continue;
    if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(e.path(), ignored);
    }
  }
}

}  // namespace

OutputFolder::OutputFolder(const std::string& out_dir) : out_dir_(out_dir) {
  const fs::path out = fs::absolute(fs::path(out_dir)).lexically_normal();
  const fs::path folder = out.filename().empty() ? out.parent_path() : out;
  if (folder.filename().empty() || folder == folder.root_path()) {
    throw UsageError("--out " + out_dir + ": name a folder to write the results in");
  }
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec)) {
    throw OutputFolderError(out_dir +
                            ": cannot write the results there: it is a file, not a folder");
  }
  fs::create_directories(folder.parent_path(), ec);
  const fs::path staging =
      folder.parent_path() / (staging_prefix(folder) + std::to_string(::getpid()));
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec)) {
    throw OutputFolderError(out_dir + ": cannot write the results there (" +
                            (ec ? ec.message() : std::string("cannot create a folder beside it")) +
                            ")");
  }
  remove_abandoned_staging(folder);
  out_dir_ = folder.string();
  staging_ = staging.string();
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

void OutputFolder::keep(const std::function<bool(const fs::path& relative)>& wanted) const {
  std::error_code ec;
  if (!fs::is_directory(out_dir_, ec)) return;
  for (auto it = fs::recursive_directory_iterator(out_dir_, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path relative = it->path().lexically_relative(out_dir_);
    const fs::path target = fs::path(staging_) / relative;
    if (it->is_directory()) continue;
    if (!it->is_regular_file() || !wanted(relative)) continue;
    fs::create_directories(target.parent_path(), ec);
    if (!ec) {
      fs::create_hard_link(it->path(), target, ec);
      if (ec) fs::copy_file(it->path(), target, ec);
    }
    if (ec) throw std::runtime_error("cannot keep " + it->path().string() + ": " + ec.message());
  }
  if (ec) throw std::runtime_error("cannot read " + out_dir_ + ": " + ec.message());
}

void OutputFolder::keep_results() const {
  keep([](const fs::path& relative) {
    const fs::path extension = relative.extension();
    return relative.parent_path().empty() && (extension == ".json" || extension == ".csv");
  });
}

void OutputFolder::commit() {
  std::error_code ec;
  if (!fs::exists(out_dir_, ec)) {
    fs::rename(staging_, out_dir_, ec);
  } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, out_dir_.c_str(), RENAME_EXCHANGE) ==
             0) {
    fs::remove_all(staging_, ec);  // now the previous results
  } else {
    // A file system without an atomic exchange: the previous folder is moved aside first.
    const fs::path previous = staging_ + ".previous";
    fs::rename(out_dir_, previous, ec);
    if (!ec) fs::rename(staging_, out_dir_, ec);
    if (!ec) fs::remove_all(previous, ec);
  }
  if (ec)
    throw std::runtime_error("cannot move the results into " + out_dir_ + ": " + ec.message());
  committed_ = true;
}

void check_output_file(const std::string& path, const std::string& option) {
  const fs::path file = fs::absolute(fs::path(path)).lexically_normal();
  const auto refuse = [&](const std::string& why) {
    throw OutputFolderError(option + " " + path + ": cannot write the file there: " + why);
  };
  std::error_code ec;
  if (file.filename().empty() || fs::is_directory(file, ec)) refuse("it is a folder");
  fs::create_directories(file.parent_path(), ec);
  if (!fs::is_directory(file.parent_path(), ec)) {
    refuse(file.parent_path().string() + " is not a folder");
  }
  // The writer's own temporary name, created and removed: the test is the write itself.
  const std::string probe = temporary_path_for(file.string());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) refuse(std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

void check_frame_count(std::uint64_t steps, int requested, const std::string& key) {
  if (requested <= 0) return;
  const std::uint64_t frames = steps / static_cast<std::uint64_t>(requested) + 1;
  if (frames > input_checks::kMaxFrames) {
    throw UsageError(key + ": expected at most " + std::to_string(input_checks::kMaxFrames) +
                     " frames, found " + std::to_string(frames) + " (a frame every " +
                     std::to_string(requested) + " of " + std::to_string(steps) + " steps)");
  }
}

int frame_interval(int steps, int requested) {
  if (requested > 0) return requested;
  return std::max(1, (steps + kAutomaticFrames / 2) / kAutomaticFrames);
}

void write_run_outputs(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                       const OutputOptions& options, const std::string& out_dir) {
  write_results(record, metrics, out_dir);
  write_file_atomically_with((std::filesystem::path(out_dir) / "run.json").string(),
                             [&](std::ostream& out) { write_record_json(out, record); });
  render_outputs(record, metrics, options, out_dir);
}

void render_outputs(const RunRecord& record, const std::vector<FilterMetrics>& metrics,
                    const OutputOptions& options, const std::string& out_dir) {
  render::RenderOptions r;
  r.width_px = options.width_px;
  r.height_px = options.height_px;
  r.every_steps = options.every_steps;
  r.ellipse_sigma = options.ellipse_sigma;
  r.ellipse_magnification = options.ellipse_magnification;
  r.jobs = options.jobs;
  r.frames = options.frames;
  r.html = options.html;
  r.pdf = options.pdf;
  r.animation = options.frames;
  r.view3d = options.view3d;
  r.camera = options.camera;
  // One bar per stage ("frames ekf", "report", ...), each closed when the next begins.
  std::unique_ptr<Progress> bar;
  std::string stage_shown;
  r.progress = [&](const std::string& stage, int done, int total) {
    if (stage != stage_shown) {
      if (bar) bar->finish();
      bar = std::make_unique<Progress>(options.progress, stage);
      stage_shown = stage;
    }
    bar->update(done, total);
  };
  const render::RenderResult result = render::render_run(record, metrics, r, out_dir);
  if (bar) bar->finish();
  for (const std::string& note : result.notes)
    std::fprintf(stderr, "slamlab: note: %s\n", note.c_str());
  if (!result.ok) throw std::runtime_error(result.error);
}

}  // namespace slamlab

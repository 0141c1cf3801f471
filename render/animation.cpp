#include "render/animation.hpp"

#include "io/atomic_file.hpp"
#include "render/png_writer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace slamlab::render {

std::string find_executable(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos)
    return access(name.c_str(), X_OK) == 0 ? name : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0 && std::filesystem::is_regular_file(candidate))
      return candidate;
  }
  return {};
}

pid_t start_process(const std::vector<std::string>& argv, const std::string& stderr_path,
                    int stdin_fd) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (stdin_fd >= 0)
    posix_spawn_file_actions_adddup2(&actions, stdin_fd, 0);
  else
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  // The child gets SIGPIPE back at its default even where this process ignores it.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  return spawned == 0 ? pid : -1;
}

int wait_process(pid_t pid) {
  if (pid <= 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_process(const std::vector<std::string>& argv, const std::string& stderr_path) {
  return wait_process(start_process(argv, stderr_path));
}

AnimationProcess::~AnimationProcess() {
  close_input();
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    wait_process(pid_);
    pid_ = -1;
  }
  discard();
}

void AnimationProcess::discard() {
  std::error_code ec;
  for (const std::string& p : {mp4_temporary_, gif_temporary_, log_path_})
    if (!p.empty()) std::filesystem::remove(p, ec);
  mp4_temporary_.clear();
  gif_temporary_.clear();
  log_path_.clear();
}

bool AnimationProcess::start(const AnimationJob& job, const std::string& mp4_path,
                             const std::string& gif_path, std::string* error) {
  mp4_path_ = mp4_path;
  gif_path_ = gif_path;
  mp4_temporary_ = temporary_path_for(mp4_path);
  gif_temporary_ = temporary_path_for(gif_path);
  log_path_ = mp4_path + ".log";
  // MP4: H.264 in yuv420p plays everywhere; the chroma subsampling needs even dimensions.
  // GIF: half size at 10 frames/s with one palette for the whole clip keeps it small; the
  // "area" scaler averages each 2x2 block, a fifth cheaper than lanczos and as sharp at half
  // size.
  const bool odd = (job.width_px % 2) != 0 || (job.height_px % 2) != 0;
  const std::string graph =
      std::string("[0:v]split[m][g];") +
      (odd ? "[m]pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white[mv];" : "[m]null[mv];") +
      "[g]fps=10,scale=640:-1:flags=area,split[a][b];[a]palettegen=max_colors=64:"
      "stats_mode=full[p];[b][p]paletteuse=dither=none[gv]";
  const std::string threads = std::to_string(std::max(1, job.threads));
  const bool raw = job.frame_pattern.empty();
  std::vector<std::string> argv = {job.ffmpeg, "-y", "-loglevel", "error"};
  if (raw) {
    argv.insert(argv.end(), {"-f", "rawvideo", "-pix_fmt", "rgb24", "-video_size",
                             std::to_string(job.width_px) + "x" + std::to_string(job.height_px),
                             "-framerate", std::to_string(job.fps), "-i", "pipe:0"});
  } else {
    argv.insert(argv.end(),
                {"-nostdin", "-framerate", std::to_string(job.fps), "-i", job.frame_pattern});
  }
  argv.insert(argv.end(), {"-filter_complex",
                           graph,
                           "-filter_complex_threads",
                           threads,
                           "-map",
                           "[mv]",
                           "-c:v",
                           "libx264",
                           "-preset",
                           "veryfast",
                           "-crf",
                           "26",
                           "-pix_fmt",
                           "yuv420p",
                           "-movflags",
                           "+faststart",
                           "-threads",
                           threads,
                           "-f",
                           "mp4",
                           mp4_temporary_,
                           "-map",
                           "[gv]",
                           "-f",
                           "gif",
                           gif_temporary_});
  int input[2] = {-1, -1};
  if (raw) {
    // A writer whose reader died gets EPIPE from write() instead of being killed.
    static const bool sigpipe_ignored = [] { return signal(SIGPIPE, SIG_IGN) != SIG_ERR; }();
    (void)sigpipe_ignored;
    // Close-on-exec: a second ffmpeg started later must not hold this pipe open.
    if (pipe2(input, O_CLOEXEC) != 0) {
      if (error) *error = "cannot make a pipe for " + job.ffmpeg + " for " + mp4_path;
      discard();
      return false;
    }
    // A larger pipe lets a whole frame row block through at once (best effort).
    fcntl(input[1], F_SETPIPE_SZ, 1 << 20);
    width_px_ = job.width_px;
    height_px_ = job.height_px;
  }
  pid_ = start_process(argv, log_path_, input[0]);
  if (input[0] >= 0) close(input[0]);
  input_fd_ = input[1];
  if (pid_ <= 0) {
    close_input();
    if (error) *error = "cannot start " + job.ffmpeg + " for " + mp4_path;
    discard();
    return false;
  }
  return true;
}

bool AnimationProcess::write_pixels(const unsigned char* data, std::size_t bytes) {
  while (bytes > 0 && input_fd_ >= 0) {
    const ssize_t written = write(input_fd_, data, bytes);
    if (written < 0) {
      if (errno == EINTR) continue;
      close_input();  // EPIPE: ffmpeg stopped reading
      return false;
    }
    data += written;
    bytes -= static_cast<std::size_t>(written);
  }
  return input_fd_ >= 0;
}

bool AnimationProcess::write_frame(cairo_surface_t* image) {
  // Packed RGB: a quarter less to copy through the pipe than Cairo's 4-byte pixels, and
  // ffmpeg converts it to yuv420p for less than it does bgr0 (bench/README.md).
  thread_local std::vector<unsigned char> rgb;
  if (cairo_image_surface_get_width(image) != width_px_ ||
      cairo_image_surface_get_height(image) != height_px_ || !pack_rgb(image, &rgb)) {
    close_input();
    return false;
  }
  return write_pixels(rgb.data(), rgb.size());
}

void AnimationProcess::close_input() {
  if (input_fd_ >= 0) close(input_fd_);
  input_fd_ = -1;
}

bool AnimationProcess::finish(std::string* error, bool keep) {
  close_input();
  const int status = wait_process(pid_);
  pid_ = -1;
  if (status == 0 && !keep) {
    discard();
    return false;
  }
  if (status != 0) {
    std::ifstream in(log_path_);
    std::string first_line;
    std::getline(in, first_line);
    if (error) {
      *error = "ffmpeg failed on " + mp4_path_ + " and " + gif_path_ +
               (first_line.empty() ? "" : ": " + first_line);
    }
    discard();
    return false;
  }
  const bool moved = move_into_place(mp4_temporary_, mp4_path_, error) &&
                     move_into_place(gif_temporary_, gif_path_, error);
  discard();
  return moved;
}

bool encode_animation(const AnimationJob& job, const std::string& mp4_path,
                      const std::string& gif_path, std::string* error) {
  AnimationProcess process;
  return process.start(job, mp4_path, gif_path, error) && process.finish(error);
}

}  // namespace slamlab::render

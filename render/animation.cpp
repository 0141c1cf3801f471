#include "render/animation.hpp"

#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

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

int run_process(const std::vector<std::string>& argv, const std::string& stderr_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

namespace {

bool run_ffmpeg(const AnimationJob& job, std::vector<std::string> output_args,
                const std::string& format, const std::string& path, std::string* error) {
  const std::string temporary = temporary_path_for(path);
  const std::string log = path + ".log";
  std::vector<std::string> argv = {job.ffmpeg,
                                   "-nostdin",
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   std::to_string(job.fps),
                                   "-i",
                                   job.frame_pattern};
  argv.insert(argv.end(), output_args.begin(), output_args.end());
  argv.insert(argv.end(),
              {"-threads", std::to_string(std::max(1, job.threads)), "-f", format, temporary});
  const int status = run_process(argv, log);
  std::error_code ec;
  if (status != 0) {
    std::ifstream in(log);
    std::string first_line;
    std::getline(in, first_line);
    if (error) *error = "ffmpeg failed on " + path + (first_line.empty() ? "" : ": " + first_line);
    std::filesystem::remove(temporary, ec);
    std::filesystem::remove(log, ec);
    return false;
  }
  std::filesystem::remove(log, ec);
  return move_into_place(temporary, path, error);
}

}  // namespace

bool encode_mp4(const AnimationJob& job, const std::string& path, std::string* error) {
  // H.264 in yuv420p plays everywhere; even dimensions are required by the chroma subsampling.
  return run_ffmpeg(
      job,
      {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white", "-c:v", "libx264", "-preset", "veryfast",
       "-crf", "26", "-pix_fmt", "yuv420p", "-movflags", "+faststart"},
      "mp4", path, error);
}

bool encode_gif(const AnimationJob& job, const std::string& path, std::string* error) {
  // Half size at 10 frames/s with one palette for the whole clip keeps the GIF small.
  return run_ffmpeg(job,
                    {"-vf",
                     "fps=10,scale=640:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=64:"
                     "stats_mode=full[p];[b][p]paletteuse=dither=none"},
                    "gif", path, error);
}

}  // namespace slamlab::render

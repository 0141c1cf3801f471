#pragma once

// Animations made by ffmpeg (run as a child process, no shell) from a PNG frame sequence.

#include <string>
#include <vector>

namespace slamlab::render {

// Full path of an executable: `name` itself when it has a slash, else searched on PATH.
// Empty when not found.
std::string find_executable(const std::string& name);

// Runs argv[0] with the arguments, stdin/stdout from /dev/null, stderr to stderr_path.
// Returns the exit status, or -1 when it could not be started.
int run_process(const std::vector<std::string>& argv, const std::string& stderr_path);

struct AnimationJob {
  std::string ffmpeg;         // full path
  std::string frame_pattern;  // ".../frame_%06d.png"
  double fps = 20.0;
  int threads = 1;
};

// Each writes to a temporary name and renames; false with the reason in *error.
bool encode_mp4(const AnimationJob& job, const std::string& path, std::string* error);
bool encode_gif(const AnimationJob& job, const std::string& path, std::string* error);

}  // namespace slamlab::render

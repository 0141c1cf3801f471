#pragma once

// Animations made by ffmpeg (run as a child process, no shell) from a PNG frame sequence
// or from frames handed over in memory through a pipe.

#include <cairo.h>
#include <sys/types.h>

#include <string>
#include <vector>

namespace slamlab::render {

// Full path of an executable: `name` itself when it has a slash, else searched on PATH.
// Empty when not found.
std::string find_executable(const std::string& name);

// Starts argv[0] with the arguments, stdin from stdin_fd (from /dev/null when negative),
// stdout to /dev/null, stderr to stderr_path. Returns its process id, or -1 when it could
// not be started.
pid_t start_process(const std::vector<std::string>& argv, const std::string& stderr_path,
                    int stdin_fd = -1);
// Waits for a started process: its exit status, or -1 when it did not exit normally.
int wait_process(pid_t pid);
// Both: the exit status, or -1 when it could not be started or did not exit normally.
int run_process(const std::vector<std::string>& argv, const std::string& stderr_path);

struct AnimationJob {
  std::string ffmpeg;         // full path
  std::string frame_pattern;  // ".../frame_%06d.png"; empty: raw frames by write_frame()
  double fps = 20.0;
  int threads = 1;
  // The frames' size: an odd one is padded to even for the MP4 (yuv420p needs it).
  int width_px = 0, height_px = 0;
};

// One ffmpeg in the background making the MP4 (H.264) and the GIF of one frame sequence in
// one pass, so that each frame is read and decoded once. Both files go to temporary names
// and are renamed by finish(); a process not finished is stopped and its files removed
// when the object goes.
class AnimationProcess {
 public:
  AnimationProcess() = default;
  AnimationProcess(const AnimationProcess&) = delete;
  AnimationProcess& operator=(const AnimationProcess&) = delete;
  ~AnimationProcess();

  // False with the reason in *error when ffmpeg could not be started.
  bool start(const AnimationJob& job, const std::string& mp4_path, const std::string& gif_path,
             std::string* error);
  bool started() const { return pid_ > 0; }
  // With an empty frame pattern: the next frame, an RGB24 (or ARGB32, alpha ignored) image
  // of the job's size, handed to ffmpeg through its standard input; blocks while ffmpeg is
  // behind. False when ffmpeg no longer reads (it failed; finish() says why) or the size
  // is not the job's.
  bool write_frame(cairo_surface_t* image);
  // The same from a copy made by pack_rgb (png_writer.hpp).
  bool write_pixels(const unsigned char* data, std::size_t bytes);
  // No more frames: ffmpeg sees the end of its input. finish() does it too.
  void close_input();
  // Waits for ffmpeg and moves both files into place; false with the reason (naming the
  // files) in *error. With keep false the files are removed instead (the input was cut
  // short): false, and *error set only when ffmpeg failed.
  bool finish(std::string* error, bool keep = true);

 private:
  void discard();
  pid_t pid_ = -1;
  int input_fd_ = -1;  // the write end of ffmpeg's standard input, raw frames only
  int width_px_ = 0, height_px_ = 0;
  std::string mp4_path_, gif_path_, mp4_temporary_, gif_temporary_, log_path_;
};

// start() and finish() at once.
bool encode_animation(const AnimationJob& job, const std::string& mp4_path,
                      const std::string& gif_path, std::string* error);

}  // namespace slamlab::render

// The animation fed from memory: frames handed over out of order reach ffmpeg in order and
// with their colours (Cairo's byte order), and a sequence missing a frame keeps no video.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "render/animation.hpp"
#include "render/cairo_util.hpp"
#include "render/fake_run.hpp"
#include "render/stages.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 64;

SurfacePtr solid(double r, double g, double b) {
  SurfacePtr image = make_image_surface(kSide, kSide);
  ContextPtr cr = make_context(image.get());
  cairo_set_source_rgb(cr.get(), r, g, b);
  cairo_paint(cr.get());
  cairo_surface_flush(image.get());
  return image;
}

struct Fixture {
  RunRecord record = fake::fake_run(fake::FakeRunOptions{41, Problem::kSlam, {"ekf"}, 4.0});
  RenderOptions options;
  fs::path out;
  std::vector<std::unique_ptr<RunView>> views;
  FrameFiles frames;
  ReportInput report;
  std::vector<std::string> notes;

  Fixture(const std::string& name, std::size_t count) {
    out = fs::temp_directory_path() / ("slamlab_feed_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(out);
    fs::create_directories(out);
    options.width_px = kSide;
    options.height_px = kSide;
    options.jobs = 1;
    views.push_back(make_map_view(options));
    frames.assign(1, std::vector<std::vector<fs::path>>(1));
    for (std::size_t i = 0; i < count; ++i)
      frames[0][0].push_back(out / ("frame_" + std::to_string(i + 1) + ".png"));
    report.filters.resize(1);
  }
  ~Fixture() { fs::remove_all(out); }
};

// The centre pixel (R, G, B) of every frame of a video, decoded by one ffmpeg; empty on
// failure.
std::vector<std::vector<int>> centre_pixels(const std::string& ffmpeg, const fs::path& video) {
  const std::string command =
      ffmpeg + " -v error -i '" + video.string() + "' -f rawvideo -pix_fmt rgb24 -";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {};
  std::vector<std::vector<int>> pixels;
  std::vector<unsigned char> rgb(static_cast<std::size_t>(kSide) * kSide * 3);
  while (std::fread(rgb.data(), 1, rgb.size(), pipe) == rgb.size()) {
    const std::size_t at = (static_cast<std::size_t>(kSide / 2) * kSide + kSide / 2) * 3;
    pixels.push_back({rgb[at], rgb[at + 1], rgb[at + 2]});
  }
  pclose(pipe);
  return pixels;
}

TEST(AnimationFeed, FramesOutOfOrderArriveInOrderWithTheirColours) {
  const std::string ffmpeg = find_executable("ffmpeg");
  if (ffmpeg.empty()) GTEST_SKIP() << "ffmpeg not installed";
  Fixture fx("order", 5);
  // Frame k's colour; the frames are handed over as 1, 0, 3, 2, 4 (each within the few
  // held ahead, as two drawing threads deliver them).
  const double colours[5][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {0.5, 0.5, 0}};
  {
    Animations animations(fx.record, fx.options, fx.out, fx.views, fx.frames);
    for (const std::size_t k : {1, 0, 3, 2, 4}) {
      SurfacePtr image = solid(colours[k][0], colours[k][1], colours[k][2]);
      animations.frame(0, 0, k, image.get());
    }
    animations.start(0, 0);  // all written: nothing more to start
    Progress progress(fx.options);
    animations.finish(progress, &fx.report, &fx.notes);
  }
  EXPECT_TRUE(fx.notes.empty()) << fx.notes.front();
  const fs::path mp4 = fx.out / "animation_ekf.mp4";
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_TRUE(fs::exists(fx.out / "animation_ekf.gif"));
  const std::vector<std::vector<int>> pixels = centre_pixels(ffmpeg, mp4);
  ASSERT_EQ(pixels.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    for (std::size_t c = 0; c < 3; ++c)  // H.264 in yuv420p is lossy: within a few levels
      EXPECT_NEAR(pixels[k][c], 255.0 * colours[k][c], 12.0) << "frame " << k << " channel " << c;
  }
}

TEST(AnimationFeed, AMissingFrameKeepsNoVideo) {
  if (find_executable("ffmpeg").empty()) GTEST_SKIP() << "ffmpeg not installed";
  Fixture fx("missing", 4);
  {
    Animations animations(fx.record, fx.options, fx.out, fx.views, fx.frames);
    SurfacePtr image = solid(0.2, 0.4, 0.6);
    animations.frame(0, 0, 0, image.get());
    animations.frame(0, 0, 1, nullptr);  // not drawn
    animations.frame(0, 0, 2, image.get());
    animations.frame(0, 0, 3, image.get());
    Progress progress(fx.options);
    animations.finish(progress, &fx.report, &fx.notes);
  }
  ASSERT_EQ(fx.notes.size(), 1u);
  EXPECT_NE(fx.notes[0].find("frames missing"), std::string::npos) << fx.notes[0];
  EXPECT_NE(fx.report.filters[0].view(ViewKind::k2d).video_note.find("frames missing"),
            std::string::npos);
  for (const fs::directory_entry& entry : fs::directory_iterator(fx.out))
    ADD_FAILURE() << "left behind: " << entry.path().filename();
}

}  // namespace
}  // namespace slamlab::render

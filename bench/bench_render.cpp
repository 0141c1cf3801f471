// Frames per second at 1280x720 including PNG encoding, with 1 and 2 threads, and the parts:
// drawing alone, our PNG encoder at a few settings, Cairo's own PNG writer; and what
// report.pdf costs a run.

#include <benchmark/benchmark.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "../tests/render/fake_run.hpp"
#include "render/draw_scene.hpp"
#include "render/png_writer.hpp"
#include "render/report.hpp"
#include "render/report_pdf.hpp"
#include "render/scene.hpp"

namespace {

using namespace slamlab;
using namespace slamlab::render;

const RunRecord& record() {
  static const RunRecord r =
      fake::fake_run(fake::FakeRunOptions{2000, Problem::kSlam, {"ekf", "ukf"}, 4.0});
  return r;
}

// Draw and encode `frames` frames spread over `jobs` threads, as render_run does.
void BM_FramesDrawAndEncode(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const int frames = 40;
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::atomic<int> next{0};
    std::atomic<std::size_t> total{0};
    auto worker = [&] {
      for (int i = next++; i < frames; i = next++) {
        const Scene scene = frame_scene(record(), 0, 10 + i * 49, SceneOptions{});
        SurfacePtr image = render_scene_image(scene, 1280, 720);
        const std::vector<unsigned char> png = encode_png(image.get());
        total += png.size();
        benchmark::DoNotOptimize(png.data());
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < jobs; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    bytes = total / frames;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_FramesDrawAndEncode)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_DrawOnly(benchmark::State& state) {
  const Scene scene = frame_scene(record(), 0, 1500, SceneOptions{});
  for (auto _ : state) {
    SurfacePtr image = render_scene_image(scene, 1280, 720);
    benchmark::DoNotOptimize(image.get());
  }
}
BENCHMARK(BM_DrawOnly)->Unit(benchmark::kMillisecond);

// Encodes one frame of the run at width x height over and over; reports the PNG's size.
void encode_frame_loop(benchmark::State& state, int width, int height,
                       const PngSettings& settings) {
  SurfacePtr image =
      render_scene_image(frame_scene(record(), 0, 1500, SceneOptions{}), width, height);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::vector<unsigned char> png = encode_png(image.get(), settings);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
}

void BM_EncodeOurs(benchmark::State& state) {
  encode_frame_loop(
      state, 1280, 720,
      PngSettings{static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
}
// (level, row filter): the frames' default (2, up) and alternatives.
BENCHMARK(BM_EncodeOurs)
    ->Args({1, 2})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({2, 2})
    ->Args({4, 2})
    ->Args({6, 2})
    ->Args({9, 2})
    ->Unit(benchmark::kMillisecond);

// The report player's frames (640x360, embedded in report.html): size matters more there.
void BM_EncodePlayerFrame(benchmark::State& state) {
  encode_frame_loop(state, 640, 360, PngSettings{static_cast<int>(state.range(0)), 2});
}
BENCHMARK(BM_EncodePlayerFrame)->Arg(1)->Arg(6)->Arg(9)->Arg(12)->Unit(benchmark::kMillisecond);

cairo_status_t count_bytes(void* closure, const unsigned char*, unsigned int length) {
  *static_cast<std::size_t*>(closure) += length;
  return CAIRO_STATUS_SUCCESS;
}

void BM_EncodeCairo(benchmark::State& state) {
  SurfacePtr image = render_scene_image(frame_scene(record(), 0, 1500, SceneOptions{}), 1280, 720);
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    cairo_surface_write_to_png_stream(image.get(), count_bytes, &bytes);
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodeCairo)->Unit(benchmark::kMillisecond);

}  // namespace

// report.pdf of a two-filter SLAM run of N steps (seed-slam has 370): tables, the vector
// figures and plots, six player frames per filter in the strip; reports the PDF's size.
void BM_ReportPdf(benchmark::State& state) {
  const RunRecord run = fake::fake_run(
      fake::FakeRunOptions{static_cast<int>(state.range(0)), Problem::kSlam, {"ekf", "ukf"}, 4.0});
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(run);
  ReportInput input;
  input.record = &run;
  input.metrics = &metrics;
  input.filters.resize(run.filters.size());
  input.date_text = "2024-01-01 00:00 UTC";
  for (std::size_t f = 0; f < run.filters.size(); ++f) {
    ReportView& view = input.filters[f].view(ViewKind::k2d);
    for (int k = 0; k < 20; ++k) {
      const int step = k * (static_cast<int>(state.range(0)) - 1) / 19;
      SurfacePtr image =
          render_scene_image(frame_scene(run, static_cast<int>(f), step, SceneOptions{}), 640, 360);
      const std::vector<unsigned char> png = encode_png(image.get(), PngSettings{6, 2});
      view.player_frames_png.emplace_back(png.begin(), png.end());
      view.player_steps.push_back(step);
      view.player_times_s.push_back(run.t_s[static_cast<std::size_t>(step)]);
    }
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string error;
    const std::string pdf = report_pdf(input, SceneOptions{}, 1280, 720, &error);
    if (pdf.empty()) state.SkipWithError(error.c_str());
    bytes = pdf.size();
    benchmark::DoNotOptimize(pdf.data());
  }
  state.counters["pdf_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_ReportPdf)->Arg(370)->Arg(2000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

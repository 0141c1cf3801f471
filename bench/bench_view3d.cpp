// The 3-D view at 1280x720 with 4x multisampling: drawing alone (GL + Cairo labels), with
// PNG encoding on 1 and 2 threads (one GL context per thread, as render_run does), and a
// whole render_run of a realistic record with and without the 3-D view.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "../tests/render/fake_run.hpp"
#include "render/png_writer.hpp"
#include "render/render.hpp"
#include "render/view3d.hpp"

namespace {

using namespace slamlab;
using namespace slamlab::render;

const RunRecord& record() {
  static const RunRecord r = fake::fake_run(fake::FakeRunOptions{2000, "slam", {"ekf", "ukf"}, 4.0});
  return r;
}

void BM_View3dDrawOnly(benchmark::State& state) {
  const CameraMode camera = state.range(0) ? CameraMode::kFollow : CameraMode::kFixed;
  const View3dSettings settings = view3d_settings(record(), SceneOptions{}, camera);
  std::string error;
  auto renderer = View3dRenderer::create(&error);
  if (!renderer) {
    state.SkipWithError(error.c_str());
    return;
  }
  const Scene3d scene = frame_scene3d(record(), 0, 1500, SceneOptions{});
  for (auto _ : state) {
    if (!renderer->render(scene, settings, 1280, 720, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    benchmark::DoNotOptimize(renderer->image());
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(renderer->description());
}
BENCHMARK(BM_View3dDrawOnly)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// 40 frames of a filter, built, drawn and PNG-encoded, spread over `jobs` threads.
void BM_View3dFramesDrawAndEncode(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const int frames = 40;
  const View3dSettings settings = view3d_settings(record(), SceneOptions{}, CameraMode::kFixed);
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::atomic<int> next{0};
    std::atomic<std::size_t> total{0};
    std::atomic<bool> failed{false};
    auto worker = [&] {
      std::string error;
      auto renderer = View3dRenderer::create(&error);
      if (!renderer) {
        failed = true;
        return;
      }
      for (int i = next++; i < frames; i = next++) {
        const Scene3d scene = frame_scene3d(record(), 0, 10 + i * 49, SceneOptions{});
        if (!renderer->render(scene, settings, 1280, 720, &error)) {
          failed = true;
          return;
        }
        const std::vector<unsigned char> png = encode_png(renderer->image());
        total += png.size();
        benchmark::DoNotOptimize(png.data());
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < jobs; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    if (failed) {
      state.SkipWithError("3-D view failed");
      return;
    }
    bytes = total / frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_View3dFramesDrawAndEncode)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// A whole render_run (2000 steps, ekf + ukf, about 200 frames each, 2 jobs, no ffmpeg),
// without (0) and with (1) the 3-D view: the cost the 3-D view adds to a run.
void BM_RenderRun(benchmark::State& state) {
  const bool view3d = state.range(0) != 0;
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record());
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("slamlab_bench_view3d_" + std::to_string(::getpid()));
  RenderOptions options;
  options.jobs = 2;
  options.ffmpeg_path = "none";
  options.date_text = "2024-01-01 00:00 UTC";
  options.view3d = view3d;
  for (auto _ : state) {
    const RenderResult result = render_run(record(), metrics, options, out.string());
    if (!result.ok) {
      state.SkipWithError(result.error.c_str());
      break;
    }
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_RenderRun)->Arg(0)->Arg(1)->Iterations(1)->Repetitions(2)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();

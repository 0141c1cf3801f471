// The 3-D view at 1280x720 with 4x multisampling: drawing alone (GL + Cairo labels), with
// PNG encoding on 1 and 2 threads (one GL context per thread, as render_run does), and a
// whole render_run of a realistic record with and without the 3-D view.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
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
  static const RunRecord r =
      fake::fake_run(fake::FakeRunOptions{2000, Problem::kSlam, {"ekf", "ukf"}, 4.0});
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
  const Scene scene = frame_scene(record(), 0, 1500, SceneOptions{});
  View3dTimings sum;
  for (auto _ : state) {
    if (!renderer->render(scene, settings, 1280, 720, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    benchmark::DoNotOptimize(renderer->image());
    const View3dTimings& t = renderer->timings();
    sum.geometry_s += t.geometry_s;
    sum.floor_s += t.floor_s;
    sum.solids_s += t.solids_s;
    sum.composite_s += t.composite_s;
    sum.labels_s += t.labels_s;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  // Where a frame's wall time goes, in milliseconds.
  const double per_frame_ms =
      1e3 / static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
  state.counters["geometry_ms"] = sum.geometry_s * per_frame_ms;
  state.counters["floor_ms"] = sum.floor_s * per_frame_ms;
  state.counters["solids_gl_ms"] = sum.solids_s * per_frame_ms;
  state.counters["composite_ms"] = sum.composite_s * per_frame_ms;
  state.counters["labels_ms"] = sum.labels_s * per_frame_ms;
  state.SetLabel(renderer->description());
}
// CPU is the whole process's: llvmpipe rasterizes on threads of its own.
BENCHMARK(BM_View3dDrawOnly)
    ->Arg(0)
    ->Arg(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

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
        const Scene scene = frame_scene(record(), 0, 10 + i * 49, SceneOptions{});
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
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_View3dFramesDrawAndEncode)
    ->Arg(1)
    ->Arg(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// A whole render_run (2000 steps, ekf + ukf, about 200 frames each, 2 jobs, no ffmpeg),
// without (0) and with (1) the 3-D view: the cost the 3-D view adds to a run.
void BM_RenderRun(benchmark::State& state) {
  const bool view3d = state.range(0) != 0;
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record());
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("slamlab_bench_view3d_" + std::to_string(::getpid()));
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
// CPU is the whole process's (llvmpipe's and the workers' threads included).
BENCHMARK(BM_RenderRun)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Repetitions(3)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// The same two runs back to back in each repetition, so that both see about the same load
// from the rest of the machine: the medians of the ratios are steadier than ratios of medians.
void BM_RenderRunRatio(benchmark::State& state) {
  const std::vector<FilterMetrics> metrics = fake::fake_metrics(record());
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("slamlab_bench_view3d_ratio_" + std::to_string(::getpid()));
  auto process_cpu_s = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  double wall[2] = {0, 0}, cpu[2] = {0, 0};
  for (auto _ : state) {
    for (int view3d = 0; view3d < 2; ++view3d) {
      RenderOptions options;
      options.jobs = 2;
      options.ffmpeg_path = "none";
      options.date_text = "2024-01-01 00:00 UTC";
      options.view3d = view3d != 0;
      const double c0 = process_cpu_s();
      const auto w0 = std::chrono::steady_clock::now();
      const RenderResult result = render_run(record(), metrics, options, out.string());
      wall[view3d] = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      cpu[view3d] = process_cpu_s() - c0;
      if (!result.ok) {
        state.SkipWithError(result.error.c_str());
        break;
      }
    }
  }
  std::filesystem::remove_all(out);
  state.counters["wall_2d_s"] = wall[0];
  state.counters["wall_3d_s"] = wall[1];
  state.counters["cpu_2d_s"] = cpu[0];
  state.counters["cpu_3d_s"] = cpu[1];
  state.counters["wall_ratio"] = wall[1] / wall[0];
  state.counters["cpu_ratio"] = cpu[1] / cpu[0];
}
BENCHMARK(BM_RenderRunRatio)
    ->Iterations(1)
    ->Repetitions(5)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();

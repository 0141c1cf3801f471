find_package(benchmark REQUIRED)

# One Google Benchmark program per file; see bench/README.md for how to run and read them.
function(slamlab_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  slamlab_target_defaults(${name})
endfunction()

slamlab_benchmark(bench_slam slamlab::sim slamlab::core)
slamlab_benchmark(bench_association slamlab::core)
slamlab_benchmark(bench_render slamlab::render slamlab::metrics slamlab::record slamlab::core)
slamlab_benchmark(bench_view3d slamlab::render slamlab::metrics slamlab::record slamlab::core)
slamlab_benchmark(bench_particles slamlab::core)
slamlab_benchmark(bench_provisional slamlab::scenario slamlab::sim slamlab::core)
target_compile_definitions(bench_provisional PRIVATE SLAMLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
slamlab_benchmark(bench_victoria slamlab::replay slamlab::metrics slamlab::record slamlab::core)
target_compile_definitions(bench_victoria PRIVATE SLAMLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
slamlab_benchmark(bench_graph slamlab::graph)
target_compile_definitions(bench_graph PRIVATE SLAMLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Not a benchmark: draws the scale figure of bench/README.md from measured results.
add_executable(scale_plot scale_plot.cpp)
target_link_libraries(scale_plot PRIVATE slamlab::render)
slamlab_target_defaults(scale_plot)

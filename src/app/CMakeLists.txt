# The wiring of a run that the slamlab command and the Python module (python/) share: a
# scenario's overrides and parameter table, the output folder and its writers, progress.
slamlab_library(app_support SOURCES scenario_setup.cpp outputs.cpp progress.cpp
                PUBLIC_DEPS slamlab::scenario slamlab::record slamlab::metrics
                PRIVATE_DEPS slamlab::core slamlab::sim slamlab::results slamlab::render slamlab::io)

add_executable(slamlab main.cpp run_command.cpp montecarlo_command.cpp bench_command.cpp
               montecarlo_output.cpp sweep.cpp sweep_command.cpp merge_command.cpp)
target_include_directories(slamlab PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(slamlab PRIVATE slamlab::app_support slamlab::core slamlab::sim
                      slamlab::metrics
                      slamlab::scenario slamlab::results slamlab::record slamlab::render
                      nlohmann_json::nlohmann_json Threads::Threads)
find_package(CLI11 2.1 CONFIG REQUIRED)
target_link_libraries(slamlab PRIVATE CLI11::CLI11)
# build/slamlab, the path the README uses.
set_target_properties(slamlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(slamlab PRIVATE SLAMLAB_VERSION="${PROJECT_VERSION}")
slamlab_target_defaults(slamlab)
install(TARGETS slamlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The replay command (src/replay).
target_sources(slamlab PRIVATE replay_command.cpp noise_file.cpp)
target_link_libraries(slamlab PRIVATE slamlab::replay)
# The graph command (src/graph).
target_sources(slamlab PRIVATE graph_command.cpp export_files.cpp)
target_link_libraries(slamlab PRIVATE slamlab::graph slamlab::io)

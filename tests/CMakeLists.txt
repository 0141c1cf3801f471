find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per group; a test is added by dropping a test_*.cpp file into the folder.
function(slamlab_test_group group)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/test_*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target slamlab_${group}_tests)
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    SLAMLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SLAMLAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SLAMLAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  slamlab_target_defaults(${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# tests/ mirrors the libraries: each group tests one library and links it alone (its own
# dependencies come with it), so a test that reaches past its library fails to compile.
slamlab_test_group(core LIBS slamlab::core)
# The smoother's solver and graph files; core for the shared numeric-Jacobian helper.
slamlab_test_group(graph LIBS slamlab::graph slamlab::core)
slamlab_test_group(io LIBS slamlab::io)
slamlab_test_group(metrics LIBS slamlab::metrics)
slamlab_test_group(scenario LIBS slamlab::scenario)
slamlab_test_group(results LIBS slamlab::results)
slamlab_test_group(replay LIBS slamlab::replay)
slamlab_test_group(render LIBS slamlab::render)
# The estimators on whole runs: simulated (sim, scenario) or replayed, scored by metrics and
# written by results. These test how the libraries work together, so they link them all.
slamlab_test_group(estimation LIBS slamlab::sim slamlab::scenario slamlab::metrics
                                   slamlab::results slamlab::replay)
# The smoother `graph` on whole simulated runs (its own group: built without the others').
slamlab_test_group(smoother LIBS slamlab::sim slamlab::scenario slamlab::metrics)
# The inputs the fuzz targets once crashed on, through the targets' own checks (fuzz/).
slamlab_test_group(fuzz LIBS slamlab::fuzz_checks)
# Long simulated runs, every step checked and the memory watched: 10^5 localization steps
# per estimator here; with SLAMLAB_SOAK, 10^6 localization and 10^5 SLAM steps per
# estimator, labelled soak (ctest -L soak), minutes each.
slamlab_test_group(soak LIBS slamlab::sim slamlab::scenario)
option(SLAMLAB_SOAK "Build and register the long soak tests (ctest label soak)" OFF)
if(SLAMLAB_SOAK AND TARGET slamlab_soak_tests)
  add_executable(slamlab_soak_long_tests soak/test_soak.cpp)
  target_link_libraries(slamlab_soak_long_tests PRIVATE slamlab::sim slamlab::scenario
                                                        GTest::gtest GTest::gtest_main)
  target_compile_definitions(slamlab_soak_long_tests PRIVATE SLAMLAB_SOAK_LONG
                             SLAMLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  slamlab_target_defaults(slamlab_soak_long_tests)
  gtest_discover_tests(slamlab_soak_long_tests TEST_PREFIX soak. DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS soak TIMEOUT 7200)
endif()
# The slamlab executable, run as a user runs it.
slamlab_test_group(app LIBS nlohmann_json::nlohmann_json)
if(TARGET slamlab_app_tests)
  add_dependencies(slamlab_app_tests slamlab)
  target_compile_definitions(slamlab_app_tests PRIVATE SLAMLAB_EXE="$<TARGET_FILE:slamlab>")
endif()

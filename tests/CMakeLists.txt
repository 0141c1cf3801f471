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

slamlab_test_group(unit LIBS slamlab::core slamlab::sim slamlab::metrics slamlab::scenario
                             slamlab::results slamlab::record)
slamlab_test_group(render LIBS slamlab::render slamlab::metrics slamlab::record slamlab::core)
slamlab_test_group(replay LIBS slamlab::replay slamlab::core slamlab::sim slamlab::metrics
                               slamlab::results)
slamlab_test_group(io LIBS slamlab::io)
slamlab_test_group(cli LIBS slamlab::core nlohmann_json::nlohmann_json)
if(TARGET slamlab_cli_tests)
  add_dependencies(slamlab_cli_tests slamlab)
  target_compile_definitions(slamlab_cli_tests PRIVATE SLAMLAB_EXE="$<TARGET_FILE:slamlab>")
endif()

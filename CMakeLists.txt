cmake_minimum_required(VERSION 3.22)
project(slamlab VERSION 0.1.0 DESCRIPTION "Localization and SLAM simulator, estimators and reports"
        LANGUAGES CXX)

option(SLAMLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SLAMLAB_NATIVE "Optimize for this machine's CPU (-march=native)" ON)
option(SLAMLAB_BUILD_APP "Build the slamlab command and its renderers" ON)
option(SLAMLAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SLAMLAB_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SLAMLAB_FUZZ "Build the libFuzzer targets of fuzz/ (clang) and only the libraries they need"
       OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/SlamlabTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# Debug information as line tables only (-g1): backtraces and profiles keep file:line, and
# the build takes about a quarter less time than with -g (measured on an Eigen-heavy file:
# 14 s vs 19 s). Configure with -DSLAMLAB_FULL_DEBUG_INFO=ON for variables in a debugger.
option(SLAMLAB_FULL_DEBUG_INFO "RelWithDebInfo with full debug information (-g)" OFF)
if(NOT SLAMLAB_FULL_DEBUG_INFO)
  string(REGEX REPLACE "(^| )-g( |$)" "\\1-g1\\2" CMAKE_CXX_FLAGS_RELWITHDEBINFO
         "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
endif()

if(SLAMLAB_SANITIZE)
  # UBSan's null and alignment checks on every access double the instrumented compile time
  # of the Eigen-heavy files (gaussian_state.cpp: 56 s with them, 37 s without, 29 s ASan
  # alone); a null or misaligned access still stops the run, through ASan's SEGV report.
  # GCC's -Wmaybe-uninitialized is unreliable under the sanitizers (false alarms inside
  # libstdc++'s <regex>), so it is off in this build only.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=alignment,null)
  # -O1: the instrumented build compiles in half the time of -O2 (52 s vs 26 s for the same
  # file) and the sanitizers still see every access; speed is measured in the normal build.
  string(REGEX REPLACE "-O[23s]" "-O1" CMAKE_CXX_FLAGS_RELWITHDEBINFO
         "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
endif()

if(SLAMLAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SLAMLAB_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  # The readers get libFuzzer's coverage and ASan + UBSan (fuzz/CMakeLists.txt); the
  # libraries below them (core, sim, metrics) are built plainly at -O1: instrumenting their
  # Eigen code would make this second cold build several times longer, and the readers'
  # inputs reach them only as option structs. The renderers, the app, the tests and the
  # bench are not built.
  string(REGEX REPLACE "-O[23s]" "-O1" CMAKE_CXX_FLAGS_RELWITHDEBINFO
         "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
  set(SLAMLAB_BUILD_TESTS OFF)
  set(SLAMLAB_BUILD_BENCH OFF)
  set(fuzz_skipped_dirs render src/app)
endif()

# The smoother's solver (Ceres) sits below core, whose graph estimator uses it.
add_subdirectory(src/graph)
add_subdirectory(src/core)
if(SLAMLAB_BUILD_APP)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(PkgConfig REQUIRED)
  foreach(dir src/io src/sim src/record src/metrics src/scenario src/results src/replay render src/app
              fuzz)
    if(dir IN_LIST fuzz_skipped_dirs)
      continue()
    endif()
    if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endif()

if(SLAMLAB_BUILD_TESTS AND SLAMLAB_BUILD_APP)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module (python/, option SLAMLAB_PYTHON): not in the sanitizer or fuzz builds,
# whose instrumented libraries an uninstrumented interpreter cannot load.
if(SLAMLAB_BUILD_APP AND NOT SLAMLAB_SANITIZE AND NOT SLAMLAB_FUZZ)
  add_subdirectory(python)
endif()
if(SLAMLAB_BUILD_BENCH AND SLAMLAB_BUILD_APP AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# The CMake package, so robot software can find_package(slamlab) and link slamlab::core.
include(CMakePackageConfigHelpers)
install(EXPORT slamlabTargets NAMESPACE slamlab:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slamlab)
configure_package_config_file(cmake/slamlabConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/slamlabConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slamlab)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/slamlabConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/slamlabConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/slamlabConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slamlab)

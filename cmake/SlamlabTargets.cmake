# Shared settings of every slamlab target.
function(slamlab_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    # Same seed, same bytes: no build may fuse a*b+c differently from another.
    -ffp-contract=off)
  if(SLAMLAB_NATIVE)
    # AVX-512 is left out: GCC 12 warns falsely inside its own AVX-512 intrinsics as Eigen
    # inlines them, and AVX2 kernels are as fast on the CPUs we run on.
    target_compile_options(${target} PRIVATE -march=native -mno-avx512f)
  endif()
endfunction()

# A library of one folder, exported as slamlab::<short_name>. Its headers are included as
# "<folder>/<file>.hpp". Each library's include directory holds a link to its own folder
# only, so a target sees the headers of the libraries it links and no others: a forbidden
# include (core including sim, render including scenario) fails to compile.
function(slamlab_library short_name)
  cmake_parse_arguments(ARG "" "INCLUDE_ROOT" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target slamlab_${short_name})
  add_library(${target} ${ARG_SOURCES})
  add_library(slamlab::${short_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${short_name}
                                             POSITION_INDEPENDENT_CODE ON)
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(include_dir ${PROJECT_BINARY_DIR}/include/${short_name})
  file(MAKE_DIRECTORY ${include_dir})
  if(NOT EXISTS ${include_dir}/${folder})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${include_dir}/${folder} SYMBOLIC)
  endif()
  # Installed, users write <slamlab/core/estimator.hpp>; the headers' own "core/..."
  # includes resolve through include/slamlab.
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${include_dir}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/slamlab>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  slamlab_target_defaults(${target})
endfunction()

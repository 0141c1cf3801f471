# The Python module `slamlab` (pybind11 over the same libraries as the slamlab command).
# Built into build/python/slamlab (PYTHONPATH=build/python imports it from the build tree) and
# installed by `cmake --install build --component python` into SLAMLAB_PYTHON_INSTALL_DIR.

# Debian's interpreter, which sees Debian's numpy, pytest and matplotlib, unless told otherwise.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(slamlab_python_default ON)
else()
  set(slamlab_python_default OFF)
endif()
option(SLAMLAB_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)"
       ${slamlab_python_default})
if(NOT SLAMLAB_PYTHON)
  message(STATUS "slamlab Python module: off")
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "SLAMLAB_PYTHON needs pybind11 (Debian: pybind11-dev, python3-dev)")
endif()
message(STATUS "slamlab Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# Where Debian's python3 looks for locally installed packages (/usr/local/lib/python3.X/
# dist-packages under the default prefix).
set(SLAMLAB_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Install folder of the Python package, relative to the prefix or absolute")
if(CMAKE_INSTALL_LIBDIR MATCHES "^lib/")  # Debian's multiarch libdir: python uses lib/
  string(REGEX REPLACE "^lib/[^/]+/" "lib/" SLAMLAB_PYTHON_INSTALL_DIR
         "${SLAMLAB_PYTHON_INSTALL_DIR}")
endif()

# NO_EXTRAS: no link-time optimization (the libraries are not built for it) and no strip.
pybind11_add_module(slamlab_python MODULE NO_EXTRAS slamlab_module.cpp)
set_target_properties(slamlab_python PROPERTIES OUTPUT_NAME _slamlab
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/slamlab)
target_link_libraries(slamlab_python PRIVATE slamlab::app_support slamlab::core slamlab::sim
                      slamlab::metrics slamlab::scenario slamlab::results slamlab::record
                      slamlab::replay slamlab::io)
slamlab_target_defaults(slamlab_python)

set(slamlab_python_files __init__.py __init__.pyi mrclam.py mrclam.pyi py.typed)
foreach(f IN LISTS slamlab_python_files)
  configure_file(slamlab/${f} ${PROJECT_BINARY_DIR}/python/slamlab/${f} COPYONLY)
endforeach()
list(TRANSFORM slamlab_python_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/slamlab/)
install(TARGETS slamlab_python LIBRARY DESTINATION ${SLAMLAB_PYTHON_INSTALL_DIR}/slamlab
        COMPONENT python)
install(FILES ${slamlab_python_files} DESTINATION ${SLAMLAB_PYTHON_INSTALL_DIR}/slamlab
        COMPONENT python)

if(SLAMLAB_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/python/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/python ${PROJECT_BINARY_DIR}/tests/python)
endif()

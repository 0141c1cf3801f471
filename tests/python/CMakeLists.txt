# The Python tests (pytest), one ctest entry per file so that `ctest -j` spreads them; label
# python. Run with the interpreter the module was built for, importing it from the build tree.
find_program(slamlab_jupyter_nbconvert jupyter-nbconvert)
file(GLOB slamlab_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS slamlab_python_tests)
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python.${test_name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${test_name} PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SLAMLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR};SLAMLAB_BUILD_DIR=${PROJECT_BINARY_DIR};SLAMLAB_EXE=$<TARGET_FILE:slamlab>;SLAMLAB_NBCONVERT=${slamlab_jupyter_nbconvert};MPLBACKEND=Agg")
endforeach()

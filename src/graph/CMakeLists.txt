# The smoother's solver: pose-landmark graphs, their analytic factors and the Ceres solve,
# and the g2o and victoria_park.txt graph files. Eigen-only headers: Ceres is included in the
# .cpp files alone, so the targets that include these headers do not compile Ceres' templates.
find_package(Ceres 2.0 REQUIRED)
# Debian's Ceres links ATLAS's libf77blas directly. ATLAS picks its kernels by the alignment
# of the arrays it is given, so the marginal covariances changed in the last bits with a
# program's allocation history (a run and its log replay, the command and Python). Linked
# before Ceres, libblas.so.3 (the reference BLAS that scripts/setup.sh selects) comes first in
# the search order and provides the BLAS symbols to Ceres and SuiteSparse as well.
find_library(SLAMLAB_BLAS_LIBRARY NAMES libblas.so.3 blas REQUIRED)
find_library(SLAMLAB_LAPACK_LIBRARY NAMES liblapack.so.3 lapack REQUIRED)
file(GLOB graph_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
slamlab_library(graph
  SOURCES ${graph_sources}
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS -Wl,--push-state,--no-as-needed ${SLAMLAB_BLAS_LIBRARY} ${SLAMLAB_LAPACK_LIBRARY}
               -Wl,--pop-state Ceres::ceres)
target_compile_definitions(slamlab_graph PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)

install(TARGETS slamlab_graph EXPORT slamlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB graph_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
install(FILES ${graph_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/slamlab/graph)

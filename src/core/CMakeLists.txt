# Every .cpp of the folder: a new estimator is its file pair and one registry entry, no
# build edit.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
slamlab_library(core
  SOURCES ${core_sources}
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS slamlab_graph)
# Fixed-size Eigen members must have the same layout in slamlab and in the software that
# links it, whatever -march either is built with.
target_compile_definitions(slamlab_core PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)

install(TARGETS slamlab_core EXPORT slamlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB core_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
install(FILES ${core_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/slamlab/core)

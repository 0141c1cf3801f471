slamlab_library(core
  SOURCES angles.cpp motion_model.cpp range_bearing.cpp unscented.cpp gaussian_state.cpp
          gaussian_filter.cpp ekf.cpp ukf.cpp dead_reckoning.cpp estimator_registry.cpp random.cpp
          association.cpp
          particle_support.cpp particle_filter.cpp landmark_tree.cpp landmark_grid.cpp fastslam.cpp
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads)
# Fixed-size Eigen members must have the same layout in slamlab and in the software that
# links it, whatever -march either is built with.
target_compile_definitions(slamlab_core PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)

install(TARGETS slamlab_core EXPORT slamlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB core_headers ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
install(FILES ${core_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/slamlab/core)

slamlab_library(sim SOURCES controller.cpp simulation.cpp run_filters.cpp slam_workload.cpp
                PRIVATE_DEPS slamlab::io
                PUBLIC_DEPS slamlab::core slamlab::record)

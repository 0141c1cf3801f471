slamlab_library(metrics SOURCES chi_square.cpp metrics.cpp montecarlo.cpp alignment.cpp PUBLIC_DEPS slamlab::core slamlab::record)

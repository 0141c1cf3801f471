slamlab_library(io SOURCES atomic_file.cpp input_checks.cpp)

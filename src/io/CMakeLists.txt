slamlab_library(io SOURCES atomic_file.cpp)

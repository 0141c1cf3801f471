slamlab_library(record SOURCES run_record.cpp PUBLIC_DEPS slamlab::core)

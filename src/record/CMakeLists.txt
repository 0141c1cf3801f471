slamlab_library(record SOURCES run_record.cpp feed.cpp PUBLIC_DEPS slamlab::core)

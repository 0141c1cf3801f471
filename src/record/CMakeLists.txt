slamlab_library(record SOURCES run_record.cpp run_loop.cpp number_text.cpp PUBLIC_DEPS slamlab::core)

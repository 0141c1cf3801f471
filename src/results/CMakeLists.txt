slamlab_library(results SOURCES results.cpp record_io.cpp PUBLIC_DEPS slamlab::metrics slamlab::record
                PRIVATE_DEPS nlohmann_json::nlohmann_json)

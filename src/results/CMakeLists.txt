slamlab_library(results SOURCES results.cpp record_io.cpp replay_results.cpp PUBLIC_DEPS slamlab::metrics slamlab::record slamlab::io
                PRIVATE_DEPS nlohmann_json::nlohmann_json)

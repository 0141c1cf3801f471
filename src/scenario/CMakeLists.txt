slamlab_library(scenario SOURCES scenario.cpp PUBLIC_DEPS slamlab::core slamlab::sim
                PRIVATE_DEPS nlohmann_json::nlohmann_json)

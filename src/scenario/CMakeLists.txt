slamlab_library(scenario
  SOURCES scenario.cpp json_reader.cpp robot_section.cpp sensor_section.cpp
          landmark_sections.cpp estimator_sections.cpp render_section.cpp
  PUBLIC_DEPS slamlab::core slamlab::sim
  PRIVATE_DEPS nlohmann_json::nlohmann_json slamlab::io)

# Real data: dataset readers (MRCLAM), the slamlab log format, the event-by-event replay
# loop and its scoring (issue 5).
slamlab_library(replay
  SOURCES text_lines.cpp mrclam.cpp slamlab_log.cpp replay.cpp
  PUBLIC_DEPS slamlab::core slamlab::record slamlab::metrics slamlab::results
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

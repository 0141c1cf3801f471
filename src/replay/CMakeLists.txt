# Real data: dataset readers (MRCLAM), the slamlab log format, the event grid that turns
# recorded events into the run loop's inputs, and the noise fit. Readers only: the run loop
# is in src/record, scoring in src/metrics, writing results in src/results.
slamlab_library(replay
  SOURCES text_lines.cpp mrclam.cpp victoria.cpp slamlab_log.cpp replay.cpp noise_fit.cpp
  PUBLIC_DEPS slamlab::core slamlab::record slamlab::io)

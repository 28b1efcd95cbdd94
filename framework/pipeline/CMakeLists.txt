# The streaming pipeline (source -> tracker -> pose -> measures -> sinks) and its two sinks,
# frames.csv and the statistics.
hemiface_add_library(
  NAME hemiface_pipeline
  SRCS
    frames_csv_writer.cc
    pipeline.cc
    statistics_sink.cc
  PUBLIC_LINK
    hemiface_util
    hemiface_stats
    hemiface_core
    hemiface_io
    hemiface_pose
    nlohmann_json::nlohmann_json
    Threads::Threads
)

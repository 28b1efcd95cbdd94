# The plugin contract: a frame, the Tracker and Measure interfaces and their registries
# (headers only).
hemiface_add_library(
  NAME hemiface_core
  PUBLIC_LINK
    hemiface_util
    hemiface_geometry
    nlohmann_json::nlohmann_json
    opencv_core
)

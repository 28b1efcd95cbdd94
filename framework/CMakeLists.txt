# framework/: nine sub-libraries, one folder and one target each (hemiface_<sub>), built in
# their dependency order; each links exactly the sub-libraries it may use
# (docs/development.md, "Layout"; tests/scripts/check_layers.py keeps includes and links to it).
set(HEMIFACE_FRAMEWORK_LIBRARIES)
foreach(sub util geometry stats core io pose pipeline phantom training)
  add_subdirectory(${sub})
  list(APPEND HEMIFACE_FRAMEWORK_LIBRARIES hemiface_${sub})
endforeach()
set(HEMIFACE_FRAMEWORK_LIBRARIES ${HEMIFACE_FRAMEWORK_LIBRARIES} PARENT_SCOPE)

# The umbrella: all nine, for the cli, the Python module and programs built against the
# installed package (find_package(hemiface): hemiface::framework).
hemiface_add_library(NAME hemiface_framework PUBLIC_LINK ${HEMIFACE_FRAMEWORK_LIBRARIES})

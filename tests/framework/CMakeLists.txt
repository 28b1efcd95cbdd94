# Mirrors framework/: one folder per sub-library.
foreach(sub util geometry stats core io pose pipeline phantom training)
  add_subdirectory(${sub})
endforeach()

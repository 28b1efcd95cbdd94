# tests of framework/geometry/ (hemiface_geometry).
foreach(unit landmark_scheme piecewise_affine procrustes)
  hemiface_add_test(FOLDER framework/geometry UNIT ${unit} LINK hemiface_framework)
endforeach()

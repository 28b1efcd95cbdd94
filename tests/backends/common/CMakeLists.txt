# tests of backends/common/.
foreach(unit chimeric_face model_cache shape_model)
  hemiface_add_test(FOLDER backends/common UNIT ${unit} LINK hemiface_backends)
endforeach()

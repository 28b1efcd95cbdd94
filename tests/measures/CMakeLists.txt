foreach(unit movement procrustes_asymmetry texture_reflection)
  hemiface_add_test(FOLDER measures UNIT ${unit} LINK hemiface_measures)
endforeach()

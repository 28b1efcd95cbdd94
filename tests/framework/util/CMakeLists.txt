# tests of framework/util/ (hemiface_util).
foreach(unit atomic_file bounded_queue csv)
  hemiface_add_test(FOLDER framework/util UNIT ${unit} LINK hemiface_framework)
endforeach()

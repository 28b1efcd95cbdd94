# tests of framework/phantom/ (hemiface_phantom).
foreach(unit phantom_2d phantom_3d phantom_script)
  hemiface_add_test(FOLDER framework/phantom UNIT ${unit} LINK hemiface_framework)
endforeach()

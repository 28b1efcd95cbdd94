# tests of framework/core/ (hemiface_core).
foreach(unit registry)
  hemiface_add_test(FOLDER framework/core UNIT ${unit} LINK hemiface_framework)
endforeach()

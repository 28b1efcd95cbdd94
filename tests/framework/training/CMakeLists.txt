# tests of framework/training/ (hemiface_training).
foreach(unit annotation_folder asymmetric_augment keyframes)
  hemiface_add_test(FOLDER framework/training UNIT ${unit} LINK hemiface_framework)
endforeach()

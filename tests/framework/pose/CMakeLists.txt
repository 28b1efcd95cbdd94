# tests of framework/pose/ (hemiface_pose).
foreach(unit face_mesh_3d tracker_pose_bias turn_calibration)
  hemiface_add_test(FOLDER framework/pose UNIT ${unit} LINK hemiface_framework)
endforeach()
hemiface_add_test(FOLDER framework/pose UNIT head_pose LINK hemiface_framework hemiface_measures)

# The shipped 3-D face model is what its script derives from ../shared/data/face3d.
add_test(NAME framework/pose/face_model_derivation COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_face_model.sh)
set_tests_properties(framework/pose/face_model_derivation PROPERTIES SKIP_RETURN_CODE 77 LABELS shared-data)

# The script that derives the shipped tracker pose bias (data/dlib68_pose_bias.txt) recovers a
# known slope; the derivation itself renders 151 phantoms (scripts/derive_pose_bias.sh, ~30 min).
add_test(NAME framework/pose/pose_bias_derivation COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/scripts/derive_pose_bias_test.py)

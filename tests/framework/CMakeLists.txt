foreach(unit agreement annotation_folder asymmetric_augment atomic_file chimeric_face bounded_queue csv distributions face_mesh_3d frames_csv frames_csv_writer image_files keyframes landmark_scheme model_cache phantom_2d phantom_script phantom_3d piecewise_affine pipeline procrustes pts_io registry shape_model statistics statistics_sink study_statistics symmetry_anova tracker_pose_bias turn_calibration video_source)
  hemiface_add_test(FOLDER framework UNIT ${unit} LINK hemiface_framework)
endforeach()
hemiface_add_test(FOLDER framework UNIT head_pose LINK hemiface_framework hemiface_measures)
# The video reader against OpenCV's on generated videos; on the shared real videos apart, so
# that their absence skips only that part.
hemiface_add_test(FOLDER framework UNIT ffmpeg_reader LINK hemiface_framework ARGS --test-case-exclude=*shared*)
add_test(NAME framework/ffmpeg_reader_shared_videos COMMAND test_framework_ffmpeg_reader --test-case=*shared*)
set_tests_properties(framework/ffmpeg_reader_shared_videos PROPERTIES SKIP_RETURN_CODE 77 LABELS shared-data)

# The shipped 3-D face model is what its script derives from ../shared/data/face3d.
add_test(NAME framework/face_model_derivation COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_face_model.sh)
set_tests_properties(framework/face_model_derivation PROPERTIES SKIP_RETURN_CODE 77 LABELS shared-data)

# The script that derives the shipped tracker pose bias (data/dlib68_pose_bias.txt) recovers a
# known slope; the derivation itself renders 151 phantoms (scripts/derive_pose_bias.sh, ~30 min).
add_test(NAME framework/pose_bias_derivation COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/scripts/derive_pose_bias_test.py)

foreach(unit agreement csv frames_csv keyframes landmark_scheme phantom piecewise_affine pipeline procrustes pts_io registry shape_model statistics video_source)
  hemiface_add_test(FOLDER framework UNIT ${unit} LINK hemiface_framework)
endforeach()

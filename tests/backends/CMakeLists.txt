add_subdirectory(common)
hemiface_add_test(FOLDER backends UNIT replay_tracker LINK hemiface_backends hemiface_measures)
hemiface_add_test(FOLDER backends UNIT dlib_tracker LINK hemiface_backends hemiface_measures)
# Includes dlib headers to compare against dlib's own predictor.
hemiface_add_test(FOLDER backends UNIT flat_shape_predictor LINK hemiface_backends dlib::dlib)
hemiface_add_test(FOLDER backends UNIT aam LINK hemiface_backends)
hemiface_add_test(FOLDER backends UNIT asm LINK hemiface_backends)

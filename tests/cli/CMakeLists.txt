hemiface_add_test(FOLDER cli UNIT measure_command LINK hemiface_backends FIXTURES_REQUIRED demo_video)
hemiface_add_test(FOLDER cli UNIT bad_input LINK hemiface_framework FIXTURES_REQUIRED demo_video)
hemiface_add_test(FOLDER cli UNIT phantom_command LINK hemiface_framework)
hemiface_add_test(FOLDER cli UNIT shared_data LINK hemiface_framework LABELS shared-data)

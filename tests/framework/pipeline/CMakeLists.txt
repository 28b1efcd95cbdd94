# tests of framework/pipeline/ (hemiface_pipeline).
foreach(unit frames_csv_writer pipeline statistics_sink)
  hemiface_add_test(FOLDER framework/pipeline UNIT ${unit} LINK hemiface_framework)
endforeach()

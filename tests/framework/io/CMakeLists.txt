# tests of framework/io/ (hemiface_io).
foreach(unit frames_table opencv_io pts_io video_source)
  hemiface_add_test(FOLDER framework/io UNIT ${unit} LINK hemiface_framework)
endforeach()
# The video reader against OpenCV's on generated videos; on the shared real videos apart, so
# that their absence skips only that part.
hemiface_add_test(FOLDER framework/io UNIT ffmpeg_reader LINK hemiface_framework ARGS --test-case-exclude=*shared*)
add_test(NAME framework/io/ffmpeg_reader_shared_videos COMMAND test_framework_io_ffmpeg_reader --test-case=*shared*)
set_tests_properties(framework/io/ffmpeg_reader_shared_videos PROPERTIES SKIP_RETURN_CODE 77 LABELS shared-data)

# `hemiface measure` as a library (cli/measure_video.h): the executable, the Python module and
# programs built against the installed package run the same code for a video. Boost stays a
# private dependency: the installed header does not include it.
hemiface_add_library(
  NAME hemiface_cli
  SRCS
    compare_trackers.cc
    json_file.cc
    measure_command.cc
    measure_options.cc
    measure_run.cc
    measure_run_resume.cc
    neutral_face.cc
    option_parsing.cc
    overlay.cc
    pose_options.cc
    pre_pass.cc
    report.cc
    report_thumbnails.cc
    run_checkpoint.cc
    run_console.cc
    run_summary.cc
  PUBLIC_LINK
    hemiface_framework
    hemiface_backends
    hemiface_measures
  PRIVATE_LINK
    Boost::program_options
)

# The page of `hemiface annotate`, compiled into the binary (plain files, no build step).
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/annotate_page/index.html kAnnotateIndexHtml embedded_index_html)
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/annotate_page/annotate.js kAnnotateJs embedded_annotate_js)
hemiface_embed(${CMAKE_CURRENT_SOURCE_DIR}/annotate_page/annotate.css kAnnotateCss embedded_annotate_css)

hemiface_add_executable(
  NAME hemiface
  SRCS
    ${embedded_index_html}
    ${embedded_annotate_js}
    ${embedded_annotate_css}
    annotate_command.cc
    annotate_server.cc
    batch_command.cc
    batch_manifest.cc
    batch_slurm.cc
    compare_command.cc
    eval_command.cc
    list_command.cc
    main.cc
    phantom_command.cc
    report_command.cc
    select_frames_command.cc
    study_analysis.cc
    study_report.cc
    study_table.cc
    train_command.cc
  LINK
    hemiface_cli
    Boost::program_options
    PkgConfig::HTTPLIB
)

# man hemiface: generated from the binary's own --help (cmake/man_page.cmake), so it cannot
# drift from the options.
if(HEMIFACE_BUILD_MAN)
  find_program(HELP2MAN help2man)
  if(NOT HELP2MAN)
    message(FATAL_ERROR "help2man not found: scripts/setup.sh installs it (Debian help2man), or configure with -DHEMIFACE_BUILD_MAN=OFF")
  endif()
  set(man_page ${CMAKE_CURRENT_BINARY_DIR}/hemiface.1)
  add_custom_command(
    OUTPUT ${man_page}
    COMMAND ${CMAKE_COMMAND} -DHEMIFACE=$<TARGET_FILE:hemiface> -DHELP2MAN=${HELP2MAN} -DOUTPUT=${man_page}
            -P ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake
    DEPENDS hemiface ${PROJECT_SOURCE_DIR}/cmake/man_page.cmake
    COMMENT "Generating the man page hemiface.1 (help2man)")
  add_custom_target(hemiface_man ALL DEPENDS ${man_page})
  install(FILES ${man_page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()

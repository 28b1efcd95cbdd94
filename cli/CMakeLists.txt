hemiface_add_executable(
  NAME hemiface
  SRCS
    compare_command.cc
    json_file.cc
    list_command.cc
    main.cc
    measure_command.cc
    measure_run.cc
    option_parsing.cc
    phantom_command.cc
    select_frames_command.cc
    train_command.cc
  LINK
    hemiface_backends
    hemiface_measures
    Boost::program_options
)

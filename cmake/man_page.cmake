# Writes the man page hemiface.1 from the CLI's own help: `hemiface --help` through help2man,
# and each command's --help as a section of its own.
# usage: cmake -DHEMIFACE=path/to/hemiface -DHELP2MAN=path/to/help2man -DOUTPUT=hemiface.1 -P man_page.cmake
set(commands measure batch compare report eval phantom select-frames annotate train list)
set(include_text "[NAME]\nhemiface \\- facial asymmetry per video frame\n")
string(APPEND include_text "[DESCRIPTION]\nhemiface tracks the face in every frame of a video (dlib, AAM, ASM or replayed landmarks), "
       "fits the head pose and measures how the two halves of the face differ. The default dlib model "
       "(/usr/share/dlib/shape_predictor_68_face_landmarks.dat, Debian libdlib-data) may not be used commercially.\n")
foreach(command ${commands})
  execute_process(COMMAND ${HEMIFACE} ${command} --help OUTPUT_VARIABLE help RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "'hemiface ${command} --help' exited with ${status}")
  endif()
  # As written (no filling); roff's escape and control characters made literal.
  string(REPLACE "\\" "\\e" help "${help}")
  string(REPLACE "\n" "\n\\&" help "\\&${help}")
  string(TOUPPER "${command}" title)
  string(APPEND include_text "[COMMAND ${title}]\n.nf\n${help}\n.fi\n")
endforeach()
string(APPEND include_text "[FILES]\n.nf\nDIR/frames.csv     one row per frame: landmarks and every measure column\n"
       "DIR/summary.json   the configuration (every option, versions, model hashes) and statistics\n"
       "~/.cache/hemiface  derived model files (HEMIFACE_CACHE_DIR; \"off\" for none)\n.fi\n")
string(APPEND include_text "[SEE ALSO]\nThe user guide in /usr/share/doc/hemiface and docs/ of the source; the Python module: python3 -c 'import hemiface; help(hemiface)'.\n")
get_filename_component(output_dir ${OUTPUT} DIRECTORY)
file(WRITE ${output_dir}/hemiface.h2m "${include_text}")
execute_process(COMMAND ${HELP2MAN} --no-info --section=1 --include=${output_dir}/hemiface.h2m
                        --output=${OUTPUT}.part ${HEMIFACE}
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "help2man failed (${status})")
endif()
file(RENAME ${OUTPUT}.part ${OUTPUT})

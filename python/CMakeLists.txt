# The Python package `hemiface`: hemiface/__init__.py (the API) and the extension module
# _hemiface (hemiface_module.cc), which runs cli/measure_video.h's MeasureVideo. In the build
# tree the package is build/python/hemiface (PYTHONPATH=build/python).
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/hemiface)

# NO_EXTRAS: no link-time optimisation of the static libraries (minutes of linking for nothing
# the -O3 objects lack).
pybind11_add_module(hemiface_python MODULE NO_EXTRAS hemiface_module.cc)
set_target_properties(hemiface_python PROPERTIES OUTPUT_NAME _hemiface LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                                                 CXX_VISIBILITY_PRESET hidden)
target_compile_options(hemiface_python PRIVATE ${HEMIFACE_WARNINGS})
target_link_libraries(hemiface_python PRIVATE hemiface_cli)

add_custom_command(OUTPUT ${package_dir}/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hemiface/__init__.py ${package_dir}/__init__.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hemiface/__init__.py)
add_custom_target(hemiface_python_files ALL DEPENDS ${package_dir}/__init__.py)

install(TARGETS hemiface_python LIBRARY DESTINATION ${HEMIFACE_PYTHON_INSTALL_DIR}/hemiface)
install(FILES hemiface/__init__.py DESTINATION ${HEMIFACE_PYTHON_INSTALL_DIR}/hemiface)

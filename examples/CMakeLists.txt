hemiface_add_executable(NAME asymmetry_of_pts SRCS asymmetry_of_pts.cc LINK hemiface_measures hemiface_io)
# Built here with the tree's targets, and outside against the installed package
# (scripts/test-package.sh).
add_subdirectory(custom_measure)

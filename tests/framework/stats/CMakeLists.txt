# tests of framework/stats/ (hemiface_stats).
foreach(unit agreement descriptive distributions study_statistics symmetry_anova)
  hemiface_add_test(FOLDER framework/stats UNIT ${unit} LINK hemiface_framework)
endforeach()

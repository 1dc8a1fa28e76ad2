# Tests of the face owner. synth_grid.cpp (the driver of fapx synth --grid) is compiled in
# directly, so its behaviour is tested without the whole CLI.
add_executable(face_test
  candide3_test.cpp
  continuity_test.cpp
  default_face_test.cpp
  deformation_test.cpp
  high_level_test.cpp
  obj_writer_test.cpp
  golden_test.cpp
  pattern_grid_test.cpp
  visual_model_test.cpp
  ${PROJECT_SOURCE_DIR}/cli/synth_grid.cpp)
target_link_libraries(face_test PRIVATE fapx_face fapx_raster fapx_test_support)
gtest_discover_tests(face_test)

# The range check over all the real data (every frame of every real track, the Greta
# libraries, every FAP at its range ends, both faces; thousands of small renders): seconds
# in the release pass, too long under the sanitizers, so that pass skips it (no_sanitize).
add_executable(face_range_test range_check_test.cpp)
target_link_libraries(face_range_test PRIVATE fapx_face fapx_raster fapx_import fapx_test_support)
gtest_discover_tests(face_range_test PROPERTIES LABELS no_sanitize)

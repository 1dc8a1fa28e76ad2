# Tests of the codec owner.
add_executable(codec_tests
  entropy_coder_test.cpp
  golden_test.cpp
  low_delay_test.cpp
  stream_format_test.cpp
  packet_search_test.cpp
  real_data_test.cpp
  recon_test.cpp
  search_test.cpp
  exhaustive_region_search.cpp
  stream_test.cpp
  hostile_stream_test.cpp
  header_copies_test.cpp
  visual_bound_test.cpp
  region_quant_test.cpp)
target_link_libraries(codec_tests PRIVATE fapx_codec fapx_test_support)
gtest_discover_tests(codec_tests DISCOVERY_TIMEOUT 60)

# The verbs end to end (the pipe against the file path, damage, errors, stats).
if(TARGET fapx)  # FAPX_CLI
  add_test(NAME codec_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:fapx>
                                  ${PROJECT_SOURCE_DIR}/samples/smile_blink.fap)
endif()

# The visual bound on the real tracks, measured on the default face: it needs the face
# library, so it is built with the player (codec_tests stays without it).
if(TARGET fapx_face)
  add_executable(codec_visual_tests visual_real_test.cpp)
  target_link_libraries(codec_visual_tests PRIVATE fapx_codec fapx_face fapx_import
                                                   fapx_test_support)
  gtest_discover_tests(codec_visual_tests DISCOVERY_TIMEOUT 60)
endif()

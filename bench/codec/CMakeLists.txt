# Benchmarks of the codec owner (programs that print their figures).
add_executable(codec_rates codec_rates.cpp)
target_link_libraries(codec_rates PRIVATE fapx_codec fapx_mpeg4 fapx_measure fapx_patterns)
target_compile_definitions(codec_rates PRIVATE FAPX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(codec_speed codec_speed.cpp)
target_link_libraries(codec_speed PRIVATE fapx_codec)
target_compile_definitions(codec_speed PRIVATE FAPX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A candidate entropy layer for a future bitstream version, measured against 2.0's int(m).
add_executable(lane_coder_bench lane_coder_bench.cpp)
target_link_libraries(lane_coder_bench PRIVATE fapx_codec)

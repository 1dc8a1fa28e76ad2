# libFuzzer harnesses of the codec owner.
add_executable(fuzz_fapx_decoder fuzz_fapx_decoder.cpp)
target_link_libraries(fuzz_fapx_decoder PRIVATE fapx_codec)
target_link_options(fuzz_fapx_decoder PRIVATE -fsanitize=fuzzer)

# The batched decoder (packet lanes) against the one-packet decoder.
add_executable(fuzz_batched_decoder fuzz_batched_decoder.cpp)
target_link_libraries(fuzz_batched_decoder PRIVATE fapx_codec)
target_link_options(fuzz_batched_decoder PRIVATE -fsanitize=fuzzer)

// Every real .fap under ../shared/data/fap through the codec with the default codebook:
// the bound holds for every FAP of every frame at Q = 1, 2, 4, 8, 16, and losslessly at 0.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>

#include "codec/codec.h"
#include "codec_test_support.h"
#include "common/test_data.h"
#include "core/fap_file.h"

namespace fapx {
namespace {

std::vector<std::filesystem::path> real_fap_files(const std::filesystem::path& data) {
  return find_fap_files(std::array{(data / "fap").string()});
}

TEST(RealData, EveryTrackRoundTripsWithinTheBound) {
  FAPX_REQUIRE_SHARED_DATA(data);
  const auto files = real_fap_files(data);
  ASSERT_GT(files.size(), 10u);
  long frames = 0;
  for (const auto& file : files) {
    const Track track = read_fap_file(file).track;
    frames += static_cast<long>(track.frames.size());
    for (int q : {0, 1, 2, 4, 8, 16}) {
      EncodeOptions options;
      options.quant = q;
      const auto bytes = encode_track(track, default_codebook(), options);
      const DecodedStream decoded = decode_stream(bytes, file.filename().string());
      EXPECT_TRUE(decoded.warnings.empty()) << file;
      EXPECT_TRUE(testing::within_bound(track, decoded.track, options)) << file << " q " << q;
    }
    EncodeOptions compact;
    compact.patterns_only = true;
    const DecodedStream po =
        decode_stream(encode_track(track, default_codebook(), compact), file.string());
    ASSERT_EQ(po.track.frames.size(), track.frames.size()) << file;
    for (std::size_t f = 0; f < track.frames.size(); ++f)
      ASSERT_EQ(po.track.frames[f].mask, track.frames[f].mask) << file << " frame " << f;
  }
  EXPECT_GT(frames, 500);
}

}  // namespace
}  // namespace fapx

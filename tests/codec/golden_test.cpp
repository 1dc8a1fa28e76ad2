// Golden streams: files whose names carry the bitstream version, decoded by every build.
// samples/golden-v<major>.<minor>-*.fapx hold streams of a generated track (hand codebook
// embedded, so they do not depend on the default codebook); tests/codec/golden/*.fap hold
// what they must decode to, exactly. Regenerate (after a deliberate format change, with a
// new version number) with FAPX_REGENERATE_GOLDEN=1; that also rewrites the fuzz seeds.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "codec/codec.h"
#include "codec/stream_format.h"
#include "codec/wire.h"
#include "codec_test_support.h"
#include "common/test_data.h"
#include "core/atomic_file.h"
#include "core/fap_file.h"

namespace fapx {
namespace {

namespace fs = std::filesystem;

struct Golden {
  std::string name;
  EncodeOptions options;
  int minor =
      wire::kVersionMinor;  // 2.1: low-delay packets; 2.2: codebook_check; 2.3: region_quant
};

std::vector<Golden> goldens() {
  EncodeOptions q2;
  q2.quant = 2;
  q2.intra_period = 20;
  q2.embed_codebook = true;
  q2.header_every = 0;  // made before the header's copies (2.0 streams hold them too)
  EncodeOptions patterns = q2;
  patterns.patterns_only = true;
  EncodeOptions lossless = q2;
  lossless.quant = 0;
  EncodeOptions low_delay = q2;  // 3-frame packets, intra every 20 frames
  low_delay.packet_frames = 3;
  EncodeOptions external = q2;  // the hand codebook named by its hash, given to the decoder
  external.embed_codebook = false;
  external.header_every = 2;    // and a copy of the header before period 2
  EncodeOptions region = q2;    // patterns-only with a visual bound on a made-up face, its
  region.patterns_only = true;  // regions at fap_quant 8 and the plain FAPs at 2
  region.visual_model = testing::synthetic_visual_model(3);
  region.region_quant = 8;
  return {{"q2", q2},
          {"patterns-only", patterns},
          {"q0", lossless},
          {"lowdelay", low_delay, wire::kVersionMinorLowDelay},
          {"codebook-check", external, wire::kVersionMinorCodebookCheck},
          {"region-quant", region, wire::kVersionMinorRegionQuant}};
}

std::string version_tag(int minor) {
  return "v" + std::to_string(wire::kVersionMajor) + "." + std::to_string(minor);
}

Track golden_source() {
  testing::SynthOptions so;
  so.frames = 60;
  so.seed = 42;
  return testing::synth_track(so);
}

void regenerate() {
  const Track source = golden_source();
  const Codebook hand = testing::hand_codebook();
  const fs::path seeds = testing::source_dir() / "fuzz" / "codec" / "seeds" / "fuzz_fapx_decoder";
  fs::create_directories(seeds);
  for (const Golden& g : goldens()) {
    const auto bytes = encode_track(source, testing::hand_codebook(), g.options);
    const std::string stem = "golden-" + version_tag(g.minor) + "-" + g.name;
    write_bytes_atomically(testing::source_dir() / "samples" / (stem + ".fapx"), bytes);
    write_fap_file(testing::source_dir() / "tests" / "codec" / "golden" / (stem + ".fap"),
                   decode_stream(bytes, stem, &hand).track);
    // Fuzz seeds: the whole stream (mode byte 0) and its first packet's payload (mode 1).
    std::vector<std::uint8_t> whole = {0};
    whole.insert(whole.end(), bytes.begin(), bytes.end());
    write_bytes_atomically(seeds / (stem + "-stream"), whole);
    const auto header = codec::parse_stream_header(bytes);
    const auto packet = codec::parse_packet(
        std::span<const std::uint8_t>(bytes).subspan(header.size), header.header.intra_period);
    std::vector<std::uint8_t> payload = {
        static_cast<std::uint8_t>(g.options.patterns_only ? 5 : 17), 19};
    payload.insert(payload.end(), packet.packet.payload.begin(), packet.packet.payload.end());
    write_bytes_atomically(seeds / (stem + "-payload"), payload);
  }
}

TEST(Golden, VersionedStreamsDecodeExactly) {
  if (std::getenv("FAPX_REGENERATE_GOLDEN")) regenerate();
  const Track source = golden_source();
  for (const Golden& g : goldens()) {
    const std::string stem = "golden-" + version_tag(g.minor) + "-" + g.name;
    const fs::path stream = testing::source_dir() / "samples" / (stem + ".fapx");
    ASSERT_TRUE(fs::exists(stream)) << stream << " missing (FAPX_REGENERATE_GOLDEN=1 makes it)";
    const auto bytes = read_file_bytes(stream);
    const Codebook hand = testing::hand_codebook();
    const DecodedStream decoded = decode_stream(  // the embedded codebook, or the hand one
        bytes, stream.string(), g.options.embed_codebook ? nullptr : &hand);
    EXPECT_EQ(bytes[5], g.minor) << stem;
    EXPECT_TRUE(decoded.warnings.empty());
    const Track expected =
        read_fap_file(testing::source_dir() / "tests" / "codec" / "golden" / (stem + ".fap")).track;
    ASSERT_EQ(decoded.track.frames.size(), expected.frames.size()) << stem;
    for (std::size_t f = 0; f < expected.frames.size(); ++f)
      ASSERT_TRUE(decoded.track.frames[f] == expected.frames[f]) << stem << " frame " << f;
    if (!g.options.patterns_only) {
      EXPECT_TRUE(testing::within_bound(source, decoded.track, g.options)) << stem;
    }
    // Today's encoder still writes these bytes (a change in the encoder's decisions shows
    // here first; the decoder check above is the compatibility promise).
    EXPECT_EQ(encode_track(source, testing::hand_codebook(), g.options), bytes) << stem;
  }
}

}  // namespace
}  // namespace fapx

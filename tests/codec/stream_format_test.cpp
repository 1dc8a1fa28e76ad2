// The byte layers of version 2: stream_header() with its range-coded descriptor (mask,
// version token, track name), the codebook_id, fps codes, and packet_position in both forms.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "codec/codec.h"
#include "codec/frame_syntax.h"
#include "codec/model_priors.h"
#include "codec/stream_format.h"
#include "codec/wire.h"
#include "codec_test_support.h"
#include "common/test_data.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace fapx {
namespace {

codec::StreamHeader sample_header() {
  codec::StreamHeader h;
  h.version_major = wire::kVersionMajor;
  h.version_minor = wire::kVersionMinor;
  h.fps = 25;
  h.fap_quant = 4;
  h.intra_period = 25;
  h.codebook_id = 0x89abcdefu;
  h.track_version = "2.1";
  h.track_name = "C:\\Users\\someone\\Work\\FACE\\exml2fap\\files\\TempFile";
  for (int fap = 3; fap <= 18; ++fap) h.fap_mask.set(static_cast<std::size_t>(fap - 1));
  return h;
}

codec::StreamHeader round_trip(const codec::StreamHeader& h) {
  const auto bytes = codec::write_stream_header(h);
  const auto parsed = codec::parse_stream_header(bytes);
  EXPECT_EQ(parsed.status, codec::ParseStatus::kOk) << parsed.problem;
  EXPECT_EQ(parsed.size, bytes.size());
  return parsed.header;
}

TEST(StreamFormat, HeaderFieldsRoundTrip) {
  std::mt19937 rng(7);
  for (double fps : {25.0, 10.0, 1.0, 29.97, 0.5, 1.0 / 3.0, 1e6, 23.976}) {
    for (int variant = 0; variant < 6; ++variant) {
      codec::StreamHeader h = sample_header();
      h.fps = fps;
      h.intra_period = 1 + static_cast<std::uint32_t>(rng() % wire::kMaxFramesPerPacket);
      h.codebook_id = static_cast<std::uint32_t>(rng());
      h.fap_quant = static_cast<std::uint8_t>(rng() % 32);
      if (variant % 2) h.flags |= wire::kFlagPatternsOnly;
      if (variant == 3) {
        h.quant_mode = wire::kQuantModeMaxError;
        h.fap_quant = 0;
        h.max_error = 0.75;
      }
      if (variant == 4) {
        h.flags |= wire::kFlagCodebookEmbedded;
        h.codebook = serialize_codebook(testing::hand_codebook());
      }
      h.fap_mask.reset();
      for (std::size_t i = 0; i < kFapCount; ++i)
        h.fap_mask.set(i, variant == 5 ? true : (rng() % 3) == 0);
      h.track_version = variant == 2 ? "" : variant == 1 ? "3.0 beta" : "2.1";
      h.track_name.clear();
      for (std::size_t c = 0; c < rng() % 80; ++c)
        h.track_name.push_back(static_cast<char>(rng() % 256));  // any byte, NUL included
      EXPECT_EQ(round_trip(h), h) << fps << " " << variant;
    }
  }
}

TEST(StreamFormat, OverlongTextIsCutAtItsLimit) {
  codec::StreamHeader h = sample_header();
  h.track_name = std::string(codec::kMaxTrackNameLength + 100, 'n');
  h.track_version = std::string(300, 'v');
  const codec::StreamHeader back = round_trip(h);
  EXPECT_EQ(back.track_name, std::string(codec::kMaxTrackNameLength, 'n'));
  EXPECT_EQ(back.track_version, std::string(codec::kMaxTrackVersionLength, 'v'));
}

TEST(StreamFormat, DescriptorCodesTextInFewerBytesThanItHas) {
  // A file-name-like track name and a mask of two runs: the descriptor is what makes the
  // version 2 header small (19 bytes of fixed fields around it for this header).
  // No text: magic 4, version 2, header_length 1, coding 1, fps 1, intra 1, codebook_id 4,
  // descriptor_length 1, descriptor, crc 4; the descriptor of one run of 16 FAPs is a few
  // bytes (68 mask bits, the version "2.1" in one bit, a zero length).
  const codec::StreamHeader h = sample_header();
  codec::StreamHeader bare = h;
  bare.track_name.clear();
  const std::size_t bare_size = codec::write_stream_header(bare).size();
  EXPECT_LE(bare_size, 19u + 4u);
  // The name: fewer than 7 bits a character (a file name: letters, digits, separators).
  const auto bytes = codec::write_stream_header(h);
  EXPECT_LT(bytes.size(), bare_size + h.track_name.size() * 7 / 8) << bytes.size();
}

TEST(StreamFormat, DamagedDescriptorIsReported) {
  const codec::StreamHeader h = sample_header();
  auto bytes = codec::write_stream_header(h);
  // Shrink descriptor_length by one byte's worth: the fields no longer fit, and the CRC is
  // made right so that only the syntax can tell.
  const std::size_t fixed = 4 + 2 + 1 + 1 + 1 + 1 + 4;  // up to descriptor_length
  bytes[fixed] = static_cast<std::uint8_t>(bytes[fixed] + 1);
  const std::uint32_t crc = codec::crc32_of(std::span(bytes).first(bytes.size() - 4));
  for (int i = 0; i < 4; ++i)
    bytes[bytes.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  const auto parsed = codec::parse_stream_header(bytes);
  EXPECT_EQ(parsed.status, codec::ParseStatus::kDamaged);
  EXPECT_NE(parsed.problem.find("header_length"), std::string::npos) << parsed.problem;
}

TEST(StreamFormat, PacketPositionCompactWhenAlignedExplicitOtherwise) {
  const std::vector<std::uint8_t> payload = {1, 2, 3, 4, 5};
  struct Case {
    std::uint64_t first;
    std::uint32_t count;
    std::uint32_t period;
    std::size_t framing;  // bytes besides the payload
  };
  // sync 2 + length 1 + position (1 or 2) [+ frame_count] + crc 4
  const Case cases[] = {{0, 25, 25, 8},    {75, 25, 25, 8},      {100, 8, 25, 9},
                        {30, 25, 25, 9},   {0, 10, 0, 9},        {2500, 7, 25, 10},
                        {3200, 25, 25, 9}, {1u << 13, 1, 0, 11}, {1u << 20, 3, 7, 12}};
  for (const Case& c : cases) {
    std::vector<std::uint8_t> out = {0xEE};  // the packet need not start the buffer
    codec::write_packet(out, c.first, c.count, payload, c.period);
    EXPECT_EQ(out.size() - 1 - payload.size(), c.framing) << c.first << "/" << c.count;
    const auto parsed = codec::parse_packet(std::span(out).subspan(1), c.period);
    ASSERT_EQ(parsed.status, codec::ParseStatus::kOk) << parsed.problem;
    EXPECT_EQ(parsed.packet.first_frame, c.first);
    EXPECT_EQ(parsed.packet.frame_count, c.count);
    EXPECT_TRUE(std::equal(parsed.packet.payload.begin(), parsed.packet.payload.end(),
                           payload.begin(), payload.end()));
    EXPECT_EQ(parsed.packet.size, out.size() - 1);
    // Every cut before the end asks for more bytes.
    for (std::size_t cut = 0; cut + 1 < out.size(); ++cut)
      EXPECT_EQ(codec::parse_packet(std::span(out).subspan(1, cut), c.period).status,
                codec::ParseStatus::kNeedMore)
          << cut;
  }
  // A compact position means nothing without an intra_period.
  std::vector<std::uint8_t> out;
  codec::write_packet(out, 25, 25, payload, 25);
  const auto parsed = codec::parse_packet(out, 0);
  EXPECT_EQ(parsed.status, codec::ParseStatus::kDamaged);
  EXPECT_NE(parsed.problem.find("frame_count 0"), std::string::npos) << parsed.problem;
}

TEST(StreamFormat, IntraFrameNumberIsCodedAgainstThePacket) {
  // Frame numbers that follow the packet positions cost next to nothing in intra frames;
  // numbers far from them still round-trip.
  const Codebook codebook = testing::hand_codebook();
  Track track = testing::synth_track(testing::SynthOptions{});
  EncodeOptions options;
  options.intra_period = 10;
  const auto plain = encode_track(track, codebook, options);
  for (std::size_t f = 0; f < track.frames.size(); ++f)
    track.frame_numbers.push_back(static_cast<long>(f) * 3 + 100000);
  const auto shifted = encode_track(track, codebook, options);
  const auto decoded = decode_stream(shifted, "shifted", &codebook);
  EXPECT_EQ(decoded.track.frame_numbers, track.frame_numbers);
  const auto first = decode_stream(plain, "plain", &codebook);
  const auto second = decode_stream(shifted, "shifted", &codebook);
  const auto header_bits = [](const DecodedStream& d) {
    return d.stats.element_bits[static_cast<std::size_t>(SyntaxElement::kFrameHeader)];
  };
  EXPECT_LT(header_bits(first) * 4, header_bits(second));
}

TEST(StreamFormat, Version1StreamsAreRefusedByName) {
  const auto dir = testing::source_dir() / "samples";
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("golden-v1.", 0) != 0) continue;
    ++seen;
    const auto bytes = read_file_bytes(entry.path());
    try {
      decode_stream(bytes, name);
      ADD_FAILURE() << name << " decoded by a version 2 decoder";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("version 1.0 not supported"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_GT(seen, 0) << "the version 1.0 golden streams are kept to check this";
}

TEST(StreamFormat, IntraRepPriorsFollowEachPatternsRange) {
  // Two patterns of one region, one trained on positive representative values, one on
  // negative ones: at the start of a packet each prices its own side cheaper.
  Codebook codebook = testing::hand_codebook();
  auto& patterns = codebook.regions[0].patterns;
  patterns[0].rep_min = 100;  // FAPU; the rep FAP 4 has QP 2, so levels 50..100 at Q=1
  patterns[0].rep_max = 200;
  patterns[1].rep_min = -200;
  patterns[1].rep_max = -100;
  patterns[2].rep_min = 0;
  patterns[2].rep_max = 0;
  const codec::CodingParams params =
      codec::make_coding_params(codebook, wire::kQuantModeFapQuant, 1, 0, false, {}, "test");
  const auto& rep_intra = params.initial.region[0].rep_intra;
  ASSERT_EQ(rep_intra.size(), 3u);
  EXPECT_LT(codec::int_cost_q8(rep_intra[0], 75), codec::int_cost_q8(rep_intra[0], -75));
  EXPECT_LT(codec::int_cost_q8(rep_intra[1], -75), codec::int_cost_q8(rep_intra[1], 75));
  // Inside the range against far outside it, same sign.
  EXPECT_LT(codec::int_cost_q8(rep_intra[0], 75), codec::int_cost_q8(rep_intra[0], 3000));
  // A pattern that only ever saw 0 makes 0 the cheap value, and a flat model is in between.
  EXPECT_LT(codec::int_cost_q8(rep_intra[2], 0), codec::int_cost_q8(codec::IntModel{}, 0));
  EXPECT_GT(codec::int_cost_q8(rep_intra[2], 75), codec::int_cost_q8(codec::IntModel{}, 75));
}

TEST(StreamFormat, ResidualModelsStartFromTheTrainedTable) {
  // The trained tables (codec/model_priors.h) start the residual models where real tracks
  // leave them: a zero residual is cheaper than with flat models, and so is a small one.
  const codec::CodingParams params = codec::make_coding_params(
      testing::hand_codebook(), wire::kQuantModeFapQuant, 4, 0, false, {}, "test");
  const codec::IntModel& spatial = params.initial.residual[1][0][0];
  EXPECT_LT(codec::int_cost_q8(spatial, 0), codec::int_cost_q8(codec::IntModel{}, 0));
  EXPECT_NE(spatial.nonzero.p0, codec::IntModel{}.nonzero.p0);
  // Every slot starts from the same row of the table.
  for (const auto& slot : params.initial.residual)
    EXPECT_EQ(slot[0][0].nonzero.p0, codec::kIntPriorP0[codec::kPriorResidual][0]);
}

}  // namespace
}  // namespace fapx

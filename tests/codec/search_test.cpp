// The encoder's region search (codec/region_search.h): its pruned, reordered pricing must
// take exactly the decision of the exhaustive pricing of the same candidates, on the real
// tracks and on generated ones that reach its corners (FAPs coming and going, intra frames,
// all-zero residuals, predictions near the level limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "codec/codec.h"
#include "codec/encoder.h"
#include "codec/region_search.h"
#include "codec_test_support.h"
#include "common/test_data.h"
#include "core/error.h"
#include "core/fap_file.h"

namespace fapx {
namespace {

// The pruning floor is the least price of an integer: never above any value's price, and
// reached by some value.
TEST(RegionSearch, IntCostFloorIsTheLeastPriceOfAnyValue) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> p0(64, 65472);
  auto random_model = [&] {
    codec::IntModel model;
    model.nonzero.p0 = static_cast<std::uint16_t>(p0(rng));
    model.negative.p0 = static_cast<std::uint16_t>(p0(rng));
    for (auto& bit : model.more) bit.p0 = static_cast<std::uint16_t>(p0(rng));
    for (auto& bit : model.mantissa_top) bit.p0 = static_cast<std::uint16_t>(p0(rng));
    return model;
  };
  for (int trial = 0; trial < 60; ++trial) {
    codec::IntModel model = random_model();
    if (trial % 3 == 1) model.nonzero.p0 = 65000;  // zero almost certain
    if (trial % 3 == 2) model.nonzero.p0 = 200;    // zero almost never
    const std::uint32_t floor = codec::int_cost_floor_q8(model);
    std::uint32_t least = UINT32_MAX;
    for (std::int64_t v = -(1 << 16); v <= (1 << 16); ++v)
      least = std::min(least, codec::int_cost_q8(model, v));
    for (std::int64_t v : {std::int64_t{1} << 40, -(std::int64_t{1} << 45)})
      least = std::min(least, codec::int_cost_q8(model, v));
    EXPECT_EQ(floor, least) << "trial " << trial;
  }
}

// Encodes with every decision checked against the exhaustive pricing (throws on a
// difference); returns the stream. vector: the search's AVX-512 pricing where the
// processor has it (the default), else FAP by FAP.
std::vector<std::uint8_t> encode_checked(const Track& track, const Codebook& codebook,
                                         const EncodeOptions& options, bool check = true,
                                         bool vector = true) {
  StreamEncoder encoder(TrackInfo{track.version, track.name, track.fps}, codebook, options);
  encoder.set_check_search(check);
  encoder.set_vector_pricing(vector);
  std::vector<std::uint8_t> out;
  for (std::size_t f = 0; f < track.frames.size(); ++f)
    encoder.push(track.frames[f], static_cast<long>(f), out);
  encoder.finish(out);
  return out;
}

std::vector<EncodeOptions> option_sets() {
  std::vector<EncodeOptions> sets;
  for (int q : {0, 1, 2, 4, 8, 16}) {
    EncodeOptions o;
    o.quant = q;
    sets.push_back(o);
  }
  EncodeOptions bounded;
  bounded.max_error = 3.0;
  sets.push_back(bounded);
  EncodeOptions compact;
  compact.patterns_only = true;
  compact.packet_search_beam = 0;  // frame by frame: the search the check applies to
  sets.push_back(compact);
  EncodeOptions whole_packets;  // the default patterns-only search (over each packet)
  whole_packets.patterns_only = true;
  sets.push_back(whole_packets);
  EncodeOptions short_packets;
  short_packets.quant = 2;
  short_packets.intra_period = 3;
  sets.push_back(short_packets);
  return sets;
}

TEST(RegionSearch, AgreesWithExhaustivePricingOnEveryRealTrack) {
  FAPX_REQUIRE_SHARED_DATA(data);
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "fap"))
    if (entry.is_regular_file() && entry.path().extension() == ".fap")
      files.push_back(entry.path());
  ASSERT_GT(files.size(), 10u);
  for (const auto& file : files) {
    const Track track = read_fap_file(file).track;
    for (const EncodeOptions& options : option_sets()) {
      std::vector<std::uint8_t> checked;
      ASSERT_NO_THROW(checked = encode_checked(track, default_codebook(), options)) << file;
      // The check changes nothing: the same bytes without it.
      EXPECT_EQ(checked, encode_checked(track, default_codebook(), options, false)) << file;
      // Both pricings decide alike (each is held to the exhaustive one where it runs).
      if (codec::RegionSearch::vector_pricing_available()) {
        EXPECT_EQ(checked, encode_checked(track, default_codebook(), options, false, false))
            << file;
      }
    }
  }
}

// The pricing FAP by FAP (processors without AVX-512) is held to the exhaustive one too,
// on the real tracks at the bounds where residuals are largest and smallest.
TEST(RegionSearch, ScalarPricingAgreesWithExhaustivePricing) {
  FAPX_REQUIRE_SHARED_DATA(data);
  std::size_t tracks = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "fap")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".fap") continue;
    ++tracks;
    const Track track = read_fap_file(entry.path()).track;
    for (int q : {0, 1, 16}) {
      EncodeOptions options;
      options.quant = q;
      ASSERT_NO_THROW(encode_checked(track, default_codebook(), options, true, false))
          << entry.path() << " quant " << q;
    }
  }
  EXPECT_GT(tracks, 10u);
}

// Where the processor has AVX-512, the search must use it (the speed of the bounded
// encoder rests on it); the skip says so where it has not.
TEST(RegionSearch, VectorPricingIsAvailableOnThisMachine) {
  if (!codec::RegionSearch::vector_pricing_available())
    GTEST_SKIP() << "no AVX-512 F/DQ/CD/BW/VL here (or a build without the kernels): the "
                    "search prices FAP by FAP";
  SUCCEED();
}

// FAPs that come and go (a FAP without a previous level is predicted spatially even in a
// temporal residual), on the generated all-FAP track.
Track with_gaps(Track track, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> coin(0, 99);
  for (FapFrame& frame : track.frames)
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap)
      if (coin(rng) < 15) frame.mask.reset(static_cast<std::size_t>(fap - 1));
  return track;
}

TEST(RegionSearch, AgreesWithExhaustivePricingWhenFapsComeAndGo) {
  testing::SynthOptions so;
  so.frames = 150;
  so.all_faps = true;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    so.seed = seed;
    const Track track = with_gaps(testing::synth_track(so), seed);
    for (const EncodeOptions& options : option_sets()) {
      ASSERT_NO_THROW(encode_checked(track, testing::hand_codebook(), options))
          << "seed " << seed << " quant " << options.quant;
      ASSERT_NO_THROW(encode_checked(track, default_codebook(), options))
          << "seed " << seed << " quant " << options.quant;
      ASSERT_NO_THROW(encode_checked(track, default_codebook(), options, true, false))
          << "seed " << seed << " quant " << options.quant << " scalar";
    }
  }
}

// Still and exactly-on-pattern frames: all-zero residuals, sent as mode "none", are the
// case the search hands to its in-order pricing.
TEST(RegionSearch, AgreesWithExhaustivePricingOnExactPatterns) {
  testing::SynthOptions so;
  so.frames = 120;
  so.noise = 0.0;
  const Track moving = testing::synth_track(so);
  Track still = moving;
  for (std::size_t f = 10; f < still.frames.size(); ++f) still.frames[f] = still.frames[10];
  for (const Track* track : {&moving, static_cast<const Track*>(&still)}) {
    for (const EncodeOptions& options : option_sets()) {
      ASSERT_NO_THROW(encode_checked(*track, testing::hand_codebook(), options));
      ASSERT_NO_THROW(encode_checked(*track, testing::hand_codebook(), options, true, false));
    }
  }
}

// A steep pattern (FAP 19 at 1000 x FAP 23, whose step is 128 times larger) and large
// values: rep levels whose predictions or motion leave the level range take the per-FAP
// range checks, and are passed over.
TEST(RegionSearch, AgreesWithExhaustivePricingNearTheLevelLimit) {
  Codebook steep;
  PatternRegion region;
  region.name = "steep";
  region.faps = {23, 19};
  region.representative = 0;
  region.patterns = {MotionPattern{0, {1, 1000}, -1e10, 1e10, 10},
                     MotionPattern{0, {1, -1000}, -1e10, 1e10, 10}};
  region.transitions = {{5, 5}, {5, 5}};
  steep.regions = {region};
  Track track;
  track.name = "steep";
  const std::array<double, 6> rep_values = {1e10, -1e10, 1e10, 300, 1e9, -1e10};
  for (std::size_t f = 0; f < 30; ++f) {
    FapFrame frame;
    frame.set(23, rep_values[f % rep_values.size()]);
    frame.set(19, static_cast<double>(f % 4));
    track.frames.push_back(frame);
  }
  EncodeOptions options;
  options.quant = 1;
  options.embed_codebook = true;
  std::vector<std::uint8_t> bytes;
  ASSERT_NO_THROW(bytes = encode_checked(track, steep, options));
  EXPECT_EQ(bytes, encode_checked(track, steep, options, true, false));
  const DecodedStream decoded = decode_stream(bytes, "steep");
  EXPECT_TRUE(decoded.warnings.empty());
  EXPECT_TRUE(testing::within_bound(track, decoded.track, options));
}

// The encoder's own range coder against the shared one: the same bytes, the same tell()
// after every symbol and the same models, over bins of every probability, bypass bits and
// integers of every class (both signs, up to the largest codable).
TEST(FrameEncoder, CodesWhatRangeEncoderCodes) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<codec::BitModel> bits_a(16), bits_b;
    std::vector<codec::IntModel> ints_a(6), ints_b;
    std::uniform_int_distribution<int> p0(3, 65533);
    for (auto& m : bits_a) m = codec::BitModel{static_cast<std::uint16_t>(p0(rng)), 0};
    for (auto& m : ints_a) m.nonzero.p0 = static_cast<std::uint16_t>(p0(rng));
    bits_b = bits_a;
    ints_b = ints_a;
    std::vector<std::uint8_t> out_a{0xAB}, out_b{0xAB};  // a prefix both must keep
    codec::RangeEncoder reference(out_a);
    codec::FrameEncoder coder(out_b);
    for (int op = 0; op < 3000; ++op) {
      const auto kind = rng() % 3;
      if (kind == 0) {
        const std::size_t m = rng() % bits_a.size();
        // Bits that follow their model, and against it.
        const int bit = (rng() % 65536 < bits_a[m].p0) != (rng() % 8 == 0) ? 0 : 1;
        reference.encode(bits_a[m], bit);
        coder.encode(bits_b[m], bit);
      } else if (kind == 1) {
        const int bit = static_cast<int>(rng() % 2);
        reference.encode_bypass(bit);
        coder.encode_bypass(bit);
      } else {
        const std::size_t m = rng() % ints_a.size();
        const int k = rng() % 4 == 0 ? static_cast<int>(rng() % 47) : static_cast<int>(rng() % 5);
        std::int64_t v = k == 0 && rng() % 2 ? 0 : static_cast<std::int64_t>(rng() >> (63 - k));
        if (rng() % 2) v = -v;
        codec::encode_int(reference, ints_a[m], v);
        coder.encode_int(ints_b[m], v);
      }
      ASSERT_EQ(reference.tell_q8(), coder.tell_q8()) << "trial " << trial << " op " << op;
    }
    reference.finish();
    coder.finish();
    EXPECT_EQ(out_a, out_b) << "trial " << trial;
    for (std::size_t m = 0; m < bits_a.size(); ++m) {
      EXPECT_EQ(bits_a[m].p0, bits_b[m].p0);
      EXPECT_EQ(bits_a[m].count, bits_b[m].count);
    }
    for (std::size_t m = 0; m < ints_a.size(); ++m) {
      EXPECT_EQ(ints_a[m].nonzero.p0, ints_b[m].nonzero.p0);
      for (std::size_t c = 0; c < ints_a[m].more.size(); ++c) {
        EXPECT_EQ(ints_a[m].more[c].p0, ints_b[m].more[c].p0);
        EXPECT_EQ(ints_a[m].mantissa_top[c].p0, ints_b[m].mantissa_top[c].p0);
      }
    }
  }
}

// Encodes with write_frame() (the default) or code_frame<EncodeSide> (reference).
std::vector<std::uint8_t> encode_with_syntax(const Track& track, const Codebook& codebook,
                                             const EncodeOptions& options, bool reference,
                                             StreamStats& stats, long frame_step = 1) {
  StreamEncoder encoder(TrackInfo{track.version, track.name, track.fps}, codebook, options);
  encoder.set_reference_syntax(reference);
  std::vector<std::uint8_t> out;
  for (std::size_t f = 0; f < track.frames.size(); ++f)
    encoder.push(track.frames[f], static_cast<long>(f) * frame_step + (f % 7 == 3 ? 5 : 0), out);
  encoder.finish(out);
  stats = encoder.stats();
  return out;
}

void expect_same_syntax(const Track& track, const Codebook& codebook, const EncodeOptions& options,
                        const std::string& what, long frame_step = 1) {
  StreamStats reference_stats, stats;
  const auto reference =
      encode_with_syntax(track, codebook, options, true, reference_stats, frame_step);
  const auto written = encode_with_syntax(track, codebook, options, false, stats, frame_step);
  EXPECT_EQ(reference, written) << what;
  EXPECT_EQ(reference_stats.element_bits, stats.element_bits) << what;
  EXPECT_EQ(reference_stats.region_bits, stats.region_bits) << what;
}

// The encoder's frame syntax (write_frame) is the shared one (code_frame): the same bytes
// and the same bits per element and region, on every real track in every mode and on
// generated tracks with FAPs coming and going, FAPs 1 and 2, and frame numbers that jump.
TEST(FrameEncoder, WritesTheSharedFrameSyntax) {
  std::vector<EncodeOptions> sets = option_sets();
  testing::SynthOptions so;
  so.frames = 120;
  so.all_faps = true;
  for (std::uint32_t seed : {4u, 5u}) {
    so.seed = seed;
    const Track track = with_gaps(testing::synth_track(so), seed);
    for (const EncodeOptions& options : sets) {
      expect_same_syntax(track, default_codebook(), options, "generated " + std::to_string(seed));
      expect_same_syntax(track, testing::hand_codebook(), options, "hand", 2);
    }
  }
  FAPX_REQUIRE_SHARED_DATA(data);
  std::size_t tracks = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "fap")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".fap") continue;
    ++tracks;
    const Track track = read_fap_file(entry.path()).track;
    for (const EncodeOptions& options : sets)
      expect_same_syntax(track, default_codebook(), options, entry.path().string());
  }
  EXPECT_GT(tracks, 10u);
}

}  // namespace
}  // namespace fapx

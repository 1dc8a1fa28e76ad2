// Bitstream 2.3's region_quant (spec/bitstream.md 3, 11.1): a visually bounded patterns-only
// stream codes the FAPs of codebook regions at QP x region_quant and the other FAPs at
// QP x fap_quant; the encoder chooses region_quant from the bound and the face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "codec/codec.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_syntax.h"
#include "codec/stream_format.h"
#include "codec/visual_bound.h"
#include "codec/wire.h"
#include "codec_test_support.h"
#include "core/error.h"

namespace fapx {
namespace {

EncodeOptions bounded(double bound, int region_quant) {
  EncodeOptions options;
  options.patterns_only = true;
  options.visual_model = testing::synthetic_visual_model(3);
  options.max_visual_error = bound;
  options.region_quant = region_quant;
  return options;
}

// FAPs a region with patterns owns in the codebook.
std::vector<bool> region_faps(const Codebook& codebook) {
  std::vector<bool> owned(kFapCount + 1, false);
  for (const PatternRegion& region : codebook.regions)
    if (!region.patterns.empty())
      for (int fap : region.faps) owned[static_cast<std::size_t>(fap)] = true;
  return owned;
}

bool multiple_of(double value, double step) {
  const double levels = value / step;
  return std::fabs(levels - std::round(levels)) < 1e-9;
}

TEST(RegionQuant, RegionFapsAtTheirStepsPlainFapsExactAtFapQuant) {
  const Codebook codebook = testing::hand_codebook();
  testing::SynthOptions synth;
  synth.frames = 40;
  synth.seed = 5;
  const Track track = testing::synth_track(synth);
  const EncodeOptions options = bounded(1.0, 6);
  const auto bytes = encode_track(track, codebook, options);
  const auto header = codec::parse_stream_header(bytes);
  ASSERT_EQ(header.status, codec::ParseStatus::kOk);
  EXPECT_EQ(header.header.version_minor, wire::kVersionMinorRegionQuant);
  EXPECT_EQ(header.header.region_quant, 6);
  EXPECT_EQ(header.header.fap_quant, 1);

  const DecodedStream decoded = decode_stream(bytes, "region quant", &codebook);
  ASSERT_TRUE(decoded.warnings.empty());
  ASSERT_EQ(decoded.track.frames.size(), track.frames.size());
  const std::vector<bool> owned = region_faps(codebook);
  std::size_t region_values = 0, plain_values = 0;
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      if (!track.frames[f].has(fap)) continue;
      const double qp = fap_info(fap).quant_step;
      const double value = decoded.track.frames[f].get(fap);
      if (owned[static_cast<std::size_t>(fap)]) {
        EXPECT_TRUE(multiple_of(value, 6 * qp)) << "frame " << f << " FAP " << fap;
        ++region_values;
      } else {  // plain: the nearest level of fap_quant 1, as in any bounded stream
        EXPECT_TRUE(multiple_of(value, qp)) << "frame " << f << " FAP " << fap;
        EXPECT_LE(std::fabs(value - track.frames[f].get(fap)), qp / 2 + 1e-9);
        ++plain_values;
      }
    }
  }
  EXPECT_GT(region_values, 0u);
  EXPECT_GT(plain_values, 0u);
  // Coarse steps or not, every region of every frame stays within the bound.
  for (double e :
       testing::region_visual_errors(track, decoded.track, codebook, *options.visual_model))
    EXPECT_LE(e, 1.0 + 1e-9);
}

TEST(RegionQuant, ChosenFromTheBoundAndTheFace) {
  const Codebook codebook = testing::hand_codebook();
  const auto model = testing::synthetic_visual_model(3);
  const codec::CodingParams params =
      codec::make_coding_params(codebook, wire::kQuantModeFapQuant, 1, 0, false, {}, "t");
  // The rule, by hand: the median over the region FAPs of QP x the longest displacement.
  std::vector<double> reach;
  for (const codec::RegionTable& region : params.regions) {
    for (int fap : region.faps) {
      double longest = 0;
      for (const VisualInfluence& v : model->influence[static_cast<std::size_t>(fap - 1)])
        longest = std::max(
            longest, std::sqrt(double{v.dx} * v.dx + double{v.dy} * v.dy + double{v.dz} * v.dz));
      reach.push_back(longest * fap_info(fap).quant_step);
    }
  }
  ASSERT_FALSE(reach.empty());
  std::sort(reach.begin(), reach.end());
  const double median = reach[reach.size() / 2];
  for (double bound : {0.05, 0.2, 0.5, 1.0, 2.0}) {
    const int expected = static_cast<int>(std::clamp(std::round(0.4 * bound / median), 1.0, 31.0));
    EXPECT_EQ(codec::region_quant_for(params, *model, bound), expected) << bound;
  }
  EXPECT_EQ(codec::region_quant_for(params, *model, 1e-6), 1);
  EXPECT_EQ(codec::region_quant_for(params, *model, 1e6), 31);
  // A tighter bound never gets coarser steps.
  int previous = 31;
  for (double bound = 4.0; bound > 0.01; bound /= 1.5) {
    const int q = codec::region_quant_for(params, *model, bound);
    EXPECT_LE(q, previous) << bound;
    previous = q;
  }

  // The encoder writes what the rule chose (the default, region_quant 0).
  testing::SynthOptions synth;
  synth.frames = 10;
  const Track track = testing::synth_track(synth);
  const double bound = 2.0;
  const int chosen = codec::region_quant_for(params, *model, bound);
  ASSERT_NE(chosen, 1) << "pick a bound whose steps differ from fap_quant";
  const auto header =
      codec::parse_stream_header(encode_track(track, codebook, bounded(bound, 0))).header;
  EXPECT_EQ(header.region_quant, chosen);
}

TEST(RegionQuant, TheSameStepsAsFapQuantStayA22Stream) {
  const Codebook codebook = testing::hand_codebook();
  testing::SynthOptions synth;
  synth.frames = 10;
  const Track track = testing::synth_track(synth);
  EncodeOptions options = bounded(1.0, 3);
  options.quant = 3;
  const auto header = codec::parse_stream_header(encode_track(track, codebook, options)).header;
  EXPECT_EQ(header.version_minor, wire::kVersionMinorCodebookCheck);
  EXPECT_EQ(header.region_quant, 0);
}

TEST(RegionQuant, OnlyWithAVisualBoundAndFapQuant) {
  const Codebook codebook = testing::hand_codebook();
  EncodeOptions plain;
  plain.region_quant = 4;
  EXPECT_THROW(StreamEncoder(TrackInfo{}, codebook, plain), Error);
  EncodeOptions max_error = bounded(1.0, 4);
  max_error.max_error = 2.0;
  EXPECT_THROW(StreamEncoder(TrackInfo{}, codebook, max_error), Error);
  EXPECT_THROW(StreamEncoder(TrackInfo{}, codebook, bounded(1.0, 32)), Error);
  EXPECT_THROW(StreamEncoder(TrackInfo{}, codebook, bounded(1.0, -1)), Error);
}

TEST(RegionQuant, HeadersWithABadRegionQuantAreDamaged) {
  codec::StreamHeader h;
  h.version_major = wire::kVersionMajor;
  h.version_minor = wire::kVersionMinorRegionQuant;
  h.codebook_check = 0x1234567890abcdefULL;
  h.codebook_id = codec::codebook_id_of(*h.codebook_check);
  h.region_quant = 12;
  const auto good = codec::parse_stream_header(codec::write_stream_header(h));
  ASSERT_EQ(good.status, codec::ParseStatus::kOk) << good.problem;
  EXPECT_EQ(good.header, h);

  h.region_quant = 32;
  auto bad = codec::parse_stream_header(codec::write_stream_header(h));
  EXPECT_EQ(bad.status, codec::ParseStatus::kDamaged);
  EXPECT_NE(bad.problem.find("region_quant 32"), std::string::npos) << bad.problem;

  h.region_quant = 4;
  h.quant_mode = wire::kQuantModeMaxError;
  h.max_error = 1.5;
  bad = codec::parse_stream_header(codec::write_stream_header(h));
  EXPECT_EQ(bad.status, codec::ParseStatus::kDamaged);
  EXPECT_NE(bad.problem.find("quant_mode 0"), std::string::npos) << bad.problem;

  // A 2.2 header has no region_quant: the same fields written as 2.2 parse with 0.
  h.quant_mode = wire::kQuantModeFapQuant;
  h.version_minor = wire::kVersionMinorCodebookCheck;
  const auto older = codec::parse_stream_header(codec::write_stream_header(h));
  ASSERT_EQ(older.status, codec::ParseStatus::kOk);
  EXPECT_EQ(older.header.region_quant, 0);
}

}  // namespace
}  // namespace fapx

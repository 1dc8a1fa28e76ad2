// The visual bound of patterns-only streams (codec/visual_bound.h), on synthetic faces: every
// region of every decoded frame within the bound, measured here by brute force from the
// model's influence lists, and motion along a direction no pattern of the codebook has still
// carried.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "codec/codec.h"
#include "codec/encoder.h"
#include "codec/frame_syntax.h"
#include "codec/visual_bound.h"
#include "codec_test_support.h"
#include "core/error.h"

namespace fapx {
namespace {

using testing::synthetic_visual_model;

struct Coded {
  std::size_t bytes = 0;
  double worst = 0;
  std::size_t frames_beyond = 0;
  double residual_bits = 0;
};

Coded code(const Track& track, const Codebook& codebook, const EncodeOptions& options,
           const VisualModel& model, double bound) {
  const auto bytes = encode_track(track, codebook, options);
  const DecodedStream decoded = decode_stream(bytes, "visual test", &codebook);
  EXPECT_TRUE(decoded.warnings.empty());
  EXPECT_EQ(decoded.track.frames.size(), track.frames.size());
  Coded c;
  c.bytes = bytes.size();
  c.residual_bits = decoded.stats.element_bits[static_cast<std::size_t>(SyntaxElement::kResidual)];
  for (double e : testing::region_visual_errors(track, decoded.track, codebook, model)) {
    c.worst = std::max(c.worst, e);
    c.frames_beyond += e > bound + 1e-9;
  }
  return c;
}

EncodeOptions bounded(std::shared_ptr<const VisualModel> model, double bound) {
  EncodeOptions options;
  options.patterns_only = true;
  options.visual_model = std::move(model);
  options.max_visual_error = bound;
  return options;
}

TEST(VisualBound, EveryRegionOfEveryFrameWithinTheBound) {
  const Codebook codebook = testing::hand_codebook();
  const auto model = synthetic_visual_model(7);
  testing::SynthOptions synth;
  synth.all_faps = true;
  synth.noise = 6.0;  // off the patterns: some regions need residual
  const Track track = testing::synth_track(synth);
  EncodeOptions plain;
  plain.patterns_only = true;
  for (const double bound : {0.25, 0.5, 1.0}) {
    const Coded without = code(track, codebook, plain, *model, bound);
    ASSERT_GT(without.frames_beyond, 0u) << "the track must need the bound at " << bound;
    for (const int beam : {kDefaultPacketSearchBeam, 0}) {  // packet search, frame by frame
      EncodeOptions options = bounded(model, bound);
      options.packet_search_beam = beam;
      const Coded with = code(track, codebook, options, *model, bound);
      EXPECT_EQ(with.frames_beyond, 0u) << "bound " << bound << " beam " << beam;
      EXPECT_LE(with.worst, bound + 1e-9) << "bound " << bound << " beam " << beam;
      EXPECT_GT(with.residual_bits, 0) << "bound " << bound;
    }
  }
  // A tighter bound costs bits; the loosest one stays below the Q=1 stream.
  const Coded loose = code(track, codebook, bounded(model, 1.0), *model, 1.0);
  const Coded tight = code(track, codebook, bounded(model, 0.25), *model, 0.25);
  EXPECT_LT(loose.bytes, tight.bytes);
  EncodeOptions q1;
  const auto q1_bytes = encode_track(track, codebook, q1);
  EXPECT_LT(loose.bytes, q1_bytes.size());
}

TEST(VisualBound, MotionNoPatternHasIsCarried) {
  // The lips move along FAP 8 up and FAP 9 down, a direction the hand codebook's lips
  // patterns all but miss (the best of them explains 4% of it); the brows follow a pattern.
  const Codebook codebook = testing::hand_codebook();
  const auto model = synthetic_visual_model(11);
  Track track;
  track.name = "unseen motion";
  track.fps = 25;
  for (int f = 0; f < 150; ++f) {
    const double a = std::round(180 * std::sin(2 * std::numbers::pi * f / 40.0));
    FapFrame frame;
    for (int fap : {4, 5, 51, 52}) frame.set(fap, 0);
    frame.set(8, a);
    frame.set(9, -a);
    const double b = std::round(120 * std::sin(2 * std::numbers::pi * f / 55.0));
    const std::vector<double> alpha = codebook.regions[1].patterns[0].alpha;
    for (std::size_t j = 0; j < alpha.size(); ++j)
      frame.set(codebook.regions[1].faps[j], std::round(alpha[j] * b));
    frame.set(3, std::round(a / 3));  // a plain FAP
    track.frames.push_back(frame);
  }
  const double bound = 0.5;
  EncodeOptions plain;
  plain.patterns_only = true;
  const Coded without = code(track, codebook, plain, *model, bound);
  EXPECT_GT(without.worst, 4 * bound) << "the patterns alone must not carry this motion";
  for (const int packet : {0, 5}) {  // one packet a second, and low delay (frame by frame)
    EncodeOptions options = bounded(model, bound);
    options.packet_frames = packet;
    const Coded with = code(track, codebook, options, *model, bound);
    EXPECT_EQ(with.frames_beyond, 0u) << "packet " << packet;
    EXPECT_LE(with.worst, bound + 1e-9) << "packet " << packet;
    EXPECT_GT(with.residual_bits, 0) << "packet " << packet;
  }
}

TEST(VisualBound, RegionErrorIsTheWorstVertexOfTheSummedDisplacements) {
  const Codebook codebook = testing::hand_codebook();
  const auto model = synthetic_visual_model(3);
  const codec::CodingParams params =
      codec::make_coding_params(codebook, 0, 1, 0, false, {}, "test codebook");
  const codec::VisualBound vb(params, *model, 1.0, 0.025);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> error(-40, 40);
  std::bernoulli_distribution masked(0.8);
  for (int trial = 0; trial < 50; ++trial) {
    std::bitset<kFapCount> mask;
    std::array<double, kFapCount> e{};
    for (std::size_t i = 2; i < kFapCount; ++i) {
      mask.set(i, masked(rng));
      e[i] = error(rng);
    }
    for (std::size_t k = 0; k < params.regions.size(); ++k) {
      std::vector<double> d(3 * model->vertex_count, 0.0);
      for (int fap : params.regions[k].faps) {
        const auto i = static_cast<std::size_t>(fap - 1);
        if (!mask.test(i)) continue;
        for (const VisualInfluence& v : model->influence[i]) {
          d[3 * v.vertex] += e[i] * v.dx;
          d[3 * v.vertex + 1] += e[i] * v.dy;
          d[3 * v.vertex + 2] += e[i] * v.dz;
        }
      }
      double worst = 0;
      for (std::uint32_t v = 0; v < model->vertex_count; ++v)
        worst = std::max(worst, std::hypot(d[3 * v], d[3 * v + 1], d[3 * v + 2]));
      EXPECT_NEAR(vb.region_error_mm(k, mask, e), worst, 1e-9 * (1 + worst)) << trial;
    }
  }
}

TEST(VisualBound, BadSettingsAreRefused) {
  const Codebook codebook = testing::hand_codebook();
  EncodeOptions options = bounded(synthetic_visual_model(1), -1);
  EXPECT_THROW(StreamEncoder(TrackInfo{}, codebook, options), Error);
  auto broken = std::make_shared<VisualModel>(*synthetic_visual_model(1));
  broken->influence[3].push_back(VisualInfluence{broken->vertex_count, 1, 0, 0});
  options = bounded(broken, 1.0);
  testing::SynthOptions synth;
  synth.frames = 3;
  EXPECT_THROW(encode_track(testing::synth_track(synth), codebook, options), Error);
}

}  // namespace
}  // namespace fapx

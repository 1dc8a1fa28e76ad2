// reconstruct_levels() and advance_state() against a literal transcription of the decoding
// process (spec/bitstream.md section 8, the per-FAP loops as first written), on random
// frames: full and holed masks, every residual mode, FAPs that join and leave, values at
// and beyond the 2^40 level limit. The fast paths of the library must give the same levels,
// the same damage verdicts and the same state, frame after frame. And code_frame() decoding
// with and without a tally (the decoder's two forms), on encoded streams and on damaged
// copies of them; and the whole codec with the portable path forced against the best one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <type_traits>
#include <vector>

#include "codec/codec.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_syntax.h"
#include "codec/stream_format.h"
#include "codec_test_support.h"
#include "patterns/codebook.h"

namespace fapx::codec {
namespace {

constexpr std::int64_t kLimit = wire::kMaxLevel;

// The state the spec describes, kept the plain way.
struct ReferenceState {
  bool have_prev = false;
  std::bitset<kFapCount> prev_mask;
  std::array<std::int64_t, kFapCount> prev_level{};
  std::array<std::uint8_t, kFapCount> prev_delta_ctx{};
  std::array<std::int64_t, kFapCount> last_change{};
  std::bitset<kFapCount> have_change;
  std::array<std::uint64_t, kFapCount> err_hold{};
  std::array<std::uint64_t, kFapCount> err_velocity{};
  std::vector<int> prev_pattern;
  std::vector<std::int64_t> prev_rep;
  std::vector<std::int64_t> rep_last_change;
  std::vector<char> rep_have_change;
  std::vector<std::uint64_t> rep_err_hold;
  std::vector<std::uint64_t> rep_err_velocity;

  void reset(std::size_t regions) {
    *this = ReferenceState{};
    prev_delta_ctx.fill(1);
    prev_pattern.assign(regions, -1);
    prev_rep.assign(regions, 0);
    rep_last_change.assign(regions, 0);
    rep_have_change.assign(regions, 0);
    rep_err_hold.assign(regions, 0);
    rep_err_velocity.assign(regions, 0);
  }
  std::int64_t velocity(std::size_t i) const {
    return have_change[i] && err_velocity[i] < err_hold[i] ? last_change[i] : 0;
  }
  std::int64_t rep_velocity(std::size_t k) const {
    return rep_have_change[k] && rep_err_velocity[k] < rep_err_hold[k] ? rep_last_change[k] : 0;
  }
};

bool in_range(std::int64_t level) { return level >= -kLimit && level <= kLimit; }

// round() of the spec: half away from zero; false when |x| >= 2^40.
bool spec_round(double x, std::int64_t& out) {
  if (!(std::fabs(x) < static_cast<double>(kLimit))) return false;
  out = x >= 0 ? static_cast<std::int64_t>(std::trunc(x + 0.5))
               : -static_cast<std::int64_t>(std::trunc(0.5 - x));
  return true;
}

std::uint64_t decayed(std::uint64_t sum, std::int64_t error) {
  const std::uint64_t magnitude =
      error < 0 ? 0 - static_cast<std::uint64_t>(error) : static_cast<std::uint64_t>(error);
  return sum - (sum >> 2) + std::min<std::uint64_t>(magnitude, 1u << 20);
}

bool reference_reconstruct(const CodingParams& params, const ReferenceState& state,
                           const FrameSyntax& frame, std::array<std::int64_t, kFapCount>& level,
                           std::array<std::int64_t, kFapCount>& motion) {
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionSyntax& rs = frame.region[k];
    if (!rs.active) continue;
    if (!in_range(rs.rep)) return false;
    const RegionTable& region = params.regions[k];
    const PatternTable& pattern = region.patterns[static_cast<std::size_t>(rs.pattern)];
    for (std::size_t j = 0; j < region.faps.size(); ++j) {
      const std::size_t i = fap_index(region.faps[j]);
      if (!frame.mask[i]) continue;
      std::int64_t moved = 0;
      if (!spec_round(pattern.ratio[j] * static_cast<double>(rs.rep - state.prev_rep[k]), moved))
        return false;
      std::int64_t value = 0;
      if (rs.mode == wire::kResidualTemporal && state.prev_mask[i]) {
        value = state.prev_level[i] + moved + state.velocity(i) + frame.coded[i];
      } else {
        if (!spec_round(pattern.ratio[j] * static_cast<double>(rs.rep), value)) return false;
        if (rs.mode != wire::kResidualNone) value += frame.coded[i];
      }
      if (!in_range(value)) return false;
      level[i] = value;
      motion[i] = moved;
    }
  }
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
    const std::size_t i = fap_index(fap);
    if (params.region_of[i] >= 0 || !frame.mask[i]) continue;
    const bool from_previous = state.have_prev && state.prev_mask[i];
    level[i] = (from_previous ? state.prev_level[i] + state.velocity(i) : 0) + frame.coded[i];
    motion[i] = 0;
    if (!in_range(level[i])) return false;
  }
  return true;
}

void reference_advance(const CodingParams& params, ReferenceState& state, const FrameSyntax& frame,
                       const std::array<std::int64_t, kFapCount>& level,
                       const std::array<std::int64_t, kFapCount>& motion) {
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionSyntax& rs = frame.region[k];
    if (!rs.active) continue;
    if (state.have_prev && state.prev_pattern[k] >= 0) {
      const std::int64_t change = rs.rep - state.prev_rep[k];
      state.rep_err_hold[k] = decayed(state.rep_err_hold[k], change);
      if (state.rep_have_change[k])
        state.rep_err_velocity[k] =
            decayed(state.rep_err_velocity[k], change - state.rep_last_change[k]);
      state.rep_last_change[k] = change;
      state.rep_have_change[k] = 1;
    }
    state.prev_pattern[k] = rs.pattern;
    state.prev_rep[k] = rs.rep;
  }
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
    const std::size_t i = fap_index(fap);
    const bool both = state.have_prev && frame.mask[i] && state.prev_mask[i];
    if (!frame.mask[i]) {
      state.have_change[i] = false;
      continue;
    }
    const int region = params.region_of[i];
    const std::uint64_t magnitude = static_cast<std::uint64_t>(std::llabs(frame.coded[i]));
    const auto capped = static_cast<std::uint8_t>(std::min<std::uint64_t>(magnitude, 2));
    if (region < 0)
      state.prev_delta_ctx[i] = both ? capped : 1;
    else
      state.prev_delta_ctx[i] =
          frame.region[static_cast<std::size_t>(region)].mode != wire::kResidualNone ? capped : 0;
    if (both) {
      const std::int64_t change = level[i] - state.prev_level[i] - motion[i];
      state.err_hold[i] = decayed(state.err_hold[i], change);
      if (state.have_change[i])
        state.err_velocity[i] = decayed(state.err_velocity[i], change - state.last_change[i]);
      state.last_change[i] = change;
    }
    state.have_change[i] = both;
    state.prev_level[i] = level[i];
  }
  state.prev_mask = frame.mask;
  state.have_prev = true;
}

// Random frames over a codebook: mostly like real streams (full masks, small residuals),
// now and then a hole in the mask, a region absent, a value near or past the limit.
class FrameMaker {
 public:
  FrameMaker(const CodingParams& params, std::uint32_t seed) : params_(params), rng_(seed) {}

  void make(FrameSyntax& frame, bool intra, const ReferenceState& state) {
    frame.mask.reset();
    const int shape = pick(10);
    for (int fap = 1; fap <= kFapCount; ++fap) {
      const bool present = shape < 6 ? true : shape < 9 ? pick(8) != 0 : pick(2) != 0;
      frame.mask.set(fap_index(fap), present);
    }
    frame.region.assign(params_.regions.size(), RegionSyntax{});
    for (std::size_t k = 0; k < params_.regions.size(); ++k) {
      const RegionTable& region = params_.regions[k];
      if (pick(12) == 0)  // the whole region absent
        for (int fap : region.faps) frame.mask.reset(fap_index(fap));
      RegionSyntax& rs = frame.region[k];
      rs.active = region_active(region, frame.mask);
      rs.pattern = static_cast<int>(pick(static_cast<int>(region.patterns.size())));
      rs.mode = intra ? pick(2) : pick(3);
      rs.rep = (state.prev_pattern.empty() || state.prev_pattern[k] < 0 ? 0 : state.prev_rep[k]) +
               small(6);
      const PatternTable& pattern = region.patterns[static_cast<std::size_t>(rs.pattern)];
      const double edge = static_cast<double>(kLimit) / std::max(pattern.max_ratio, 1e-9);
      switch (pick(40)) {  // the limits: |ratio x R| around 2^40, R itself around 2^40
        case 0:
          rs.rep = static_cast<std::int64_t>(std::min(edge, 2e12)) + small(2);
          break;
        case 1:
          rs.rep = -static_cast<std::int64_t>(std::min(edge, 2e12)) + small(2);
          break;
        case 2:
          rs.rep = (pick(2) ? 1 : -1) * kLimit + small(1);
          break;
        default:
          break;
      }
    }
    for (std::size_t i = 0; i < kFapCount; ++i) {
      frame.coded[i] = small(pick(4) == 0 ? 200 : 3);
      if (pick(300) == 0) frame.coded[i] = (pick(2) ? 1 : -1) * (kLimit + small(2));
    }
  }

 private:
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  std::int64_t small(int spread) {
    return std::uniform_int_distribution<int>(-spread, spread)(rng_);
  }

  const CodingParams& params_;
  std::mt19937 rng_;
};

void expect_same_state(const CodingParams& params, const CodingState& state,
                       const ReferenceState& ref, long step) {
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
    const std::size_t i = fap_index(fap);
    ASSERT_EQ(state.prev_mask[i], ref.prev_mask[i]) << "step " << step << " FAP " << fap;
    ASSERT_EQ(velocity(state, i), ref.velocity(i)) << "step " << step << " FAP " << fap;
    ASSERT_EQ(state.prev_delta_ctx[i], ref.prev_delta_ctx[i]) << "step " << step << " FAP " << fap;
    if (ref.prev_mask[i]) {
      ASSERT_EQ(state.prev_level[i], ref.prev_level[i]) << "step " << step << " FAP " << fap;
    }
  }
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    ASSERT_EQ(state.prev_pattern[k], ref.prev_pattern[k]) << "step " << step << " region " << k;
    ASSERT_EQ(state.prev_rep[k], ref.prev_rep[k]) << "step " << step << " region " << k;
    ASSERT_EQ(rep_velocity(state, k), ref.rep_velocity(k)) << "step " << step << " region " << k;
  }
}

// Runs `frames` random frames; a damaged frame ends the packet, as in the decoder.
void compare_on_random_frames(const CodingParams& params, std::uint32_t seed, long frames,
                              long& damaged, long& fast_regions_seen) {
  CodingState state;
  ReferenceState ref;
  state.reset(params);
  ref.reset(params.regions.size());
  FrameMaker maker(params, seed);
  FrameSyntax frame;
  std::array<std::int64_t, kFapCount> level{}, motion{}, ref_level{}, ref_motion{};
  for (long step = 0; step < frames; ++step) {
    maker.make(frame, !state.have_prev, ref);
    for (std::size_t k = 0; k < params.regions.size(); ++k)
      fast_regions_seen +=
          frame.region[k].active && (params.regions[k].fap_set & ~frame.mask).none();
    const bool good = reconstruct_levels(params, state, frame, level, motion);
    const bool ref_good = reference_reconstruct(params, ref, frame, ref_level, ref_motion);
    ASSERT_EQ(good, ref_good) << "damage verdict, step " << step;
    if (!good || step % 50 == 49) {  // damage, or the next packet
      damaged += !good;
      state.reset(params);
      ref.reset(params.regions.size());
      continue;
    }
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const std::size_t i = fap_index(fap);
      if (!frame.mask[i]) continue;
      ASSERT_EQ(level[i], ref_level[i]) << "step " << step << " FAP " << fap;
      ASSERT_EQ(motion[i], ref_motion[i]) << "step " << step << " FAP " << fap;
    }
    advance_state(params, state, frame, level, motion);
    reference_advance(params, ref, frame, ref_level, ref_motion);
    expect_same_state(params, state, ref, step);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

std::bitset<kFapCount> all_faps() { return std::bitset<kFapCount>().set(); }

template <class T>
bool same_bytes(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// reset() copies the initial models field by field, and of the plain FAPs' models only
// those of plain FAPs: every model the syntax can read must come back, whatever the packet
// before did to it.
TEST(Reconstruct, ResetRestoresEveryModelTheSyntaxReads) {
  for (const Codebook& codebook : {default_codebook(), fapx::testing::hand_codebook()}) {
    const CodingParams params =
        make_coding_params(codebook, wire::kQuantModeFapQuant, 1, 0, false, all_faps(), "t");
    CodingState state;
    state.reset(params);
    // Every model moved away from its prior, as a packet's updates would.
    auto scramble = [](auto& models) {
      auto* bytes = reinterpret_cast<unsigned char*>(&models);
      for (std::size_t b = 0; b < sizeof(models); ++b)
        bytes[b] ^= static_cast<unsigned char>(b | 1);
    };
    Models& m = state.models;
    scramble(m.frame_number_next);
    scramble(m.frame_number_intra);
    scramble(m.frame_number_jump);
    scramble(m.mask_as_header);
    scramble(m.mask_same);
    scramble(m.mask_bit);
    scramble(m.mask_change);
    scramble(m.viseme_same);
    scramble(m.expression_same);
    scramble(m.viseme_field);
    scramble(m.expression_field);
    scramble(m.residual);
    scramble(m.plain_intra);
    scramble(m.plain_delta);
    for (RegionModels& r : m.region) {
      for (BitModel& b : r.pattern_tree) scramble(b);
      for (IntModel& i : r.rep_intra) scramble(i);
      scramble(r.rep_delta);
      scramble(r.mode_coded);
      scramble(r.mode_temporal);
    }
    state.reset(params);
    const Models& want = params.initial;
    EXPECT_TRUE(same_bytes(m.frame_number_next, want.frame_number_next));
    EXPECT_TRUE(same_bytes(m.frame_number_intra, want.frame_number_intra));
    EXPECT_TRUE(same_bytes(m.frame_number_jump, want.frame_number_jump));
    EXPECT_TRUE(same_bytes(m.mask_as_header, want.mask_as_header));
    EXPECT_TRUE(same_bytes(m.mask_same, want.mask_same));
    EXPECT_TRUE(same_bytes(m.mask_bit, want.mask_bit));
    EXPECT_TRUE(same_bytes(m.mask_change, want.mask_change));
    EXPECT_TRUE(same_bytes(m.viseme_same, want.viseme_same));
    EXPECT_TRUE(same_bytes(m.expression_same, want.expression_same));
    EXPECT_TRUE(same_bytes(m.viseme_field, want.viseme_field));
    EXPECT_TRUE(same_bytes(m.expression_field, want.expression_field));
    EXPECT_TRUE(same_bytes(m.residual, want.residual));
    ASSERT_EQ(m.region.size(), want.region.size());
    for (std::size_t k = 0; k < m.region.size(); ++k) {
      const RegionModels& got = m.region[k];
      const RegionModels& initial = want.region[k];
      ASSERT_EQ(got.pattern_tree.size(), initial.pattern_tree.size());
      for (std::size_t n = 0; n < got.pattern_tree.size(); ++n)
        EXPECT_TRUE(same_bytes(got.pattern_tree[n], initial.pattern_tree[n]));
      ASSERT_EQ(got.rep_intra.size(), initial.rep_intra.size());
      for (std::size_t p = 0; p < got.rep_intra.size(); ++p)
        EXPECT_TRUE(same_bytes(got.rep_intra[p], initial.rep_intra[p]));
      EXPECT_TRUE(same_bytes(got.rep_delta, initial.rep_delta));
      EXPECT_TRUE(same_bytes(got.mode_coded, initial.mode_coded));
      EXPECT_TRUE(same_bytes(got.mode_temporal, initial.mode_temporal));
    }
    EXPECT_FALSE(params.plain.empty());
    for (const std::size_t i : params.plain) {
      EXPECT_TRUE(same_bytes(m.plain_intra[i], want.plain_intra[i])) << "FAP " << i + 1;
      EXPECT_TRUE(same_bytes(m.plain_delta[i], want.plain_delta[i])) << "FAP " << i + 1;
    }
  }
}

TEST(Reconstruct, MatchesTheSpecOnRandomFramesDefaultCodebook) {
  const CodingParams params = make_coding_params(default_codebook(), wire::kQuantModeFapQuant, 1, 0,
                                                 false, all_faps(), "t");
  long damaged = 0;
  long fast = 0;
  compare_on_random_frames(params, 1, 20000, damaged, fast);
  // The run must have exercised both verdicts and the fully masked regions.
  EXPECT_GT(damaged, 20);
  EXPECT_GT(fast, 20000);
}

TEST(Reconstruct, MatchesTheSpecWithOtherStepsAndCodebooks) {
  long damaged = 0;
  long fast = 0;
  const CodingParams max_error = make_coding_params(default_codebook(), wire::kQuantModeMaxError, 0,
                                                    0.75, true, all_faps(), "t");
  compare_on_random_frames(max_error, 2, 5000, damaged, fast);
  const CodingParams coarse = make_coding_params(default_codebook(), wire::kQuantModeFapQuant, 31,
                                                 0, false, all_faps(), "t");
  compare_on_random_frames(coarse, 3, 5000, damaged, fast);
  // Few regions, many plain FAPs.
  const CodingParams hand = make_coding_params(
      fapx::testing::hand_codebook(), wire::kQuantModeFapQuant, 2, 0, false, all_faps(), "t");
  compare_on_random_frames(hand, 4, 5000, damaged, fast);
  EXPECT_GT(damaged, 10);
}

}  // namespace
}  // namespace fapx::codec

namespace fapx::codec {
namespace {

TEST(Reconstruct, LevelsToFapuIsTheProductOrZero) {
  std::mt19937 rng(5);
  std::array<std::int64_t, kFapCount> level{}, present{};
  std::array<double, kFapCount> step{}, out{};
  const std::array<std::int64_t, 8> edges = {
      0,    1, -1, wire::kMaxLevel, -wire::kMaxLevel, wire::kMaxLevel - 1, -(wire::kMaxLevel - 1),
      12345};
  for (int round = 0; round < 200; ++round) {
    for (std::size_t i = 0; i < kFapCount; ++i) {
      level[i] = round < 8 ? edges[static_cast<std::size_t>(round)]
                           : std::uniform_int_distribution<std::int64_t>(-wire::kMaxLevel,
                                                                         wire::kMaxLevel)(rng) >>
                                 (rng() % 41);
      present[i] = rng() % 5 != 0;
      step[i] = std::uniform_real_distribution<double>(0.01, 40.0)(rng);
    }
    out.fill(-7.0);
    levels_to_fapu(level, present, step, out);
    for (std::size_t i = fap_index(kFirstLowLevelFap); i < kFapCount; ++i) {
      const double expected = present[i] ? static_cast<double>(level[i]) * step[i] : 0.0;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(out[i]), std::bit_cast<std::uint64_t>(expected))
          << "level " << level[i] << " step " << step[i];
    }
  }
}

}  // namespace
}  // namespace fapx::codec

namespace fapx::codec {
namespace {

TEST(Reconstruct, RoundIsHalfAwayFromZeroAsTheSpecWritesIt) {
  std::vector<double> xs = {0.0,
                            -0.0,
                            0.5,
                            -0.5,
                            1.5,
                            -1.5,
                            2.5,
                            -2.5,
                            0.49999999999999994,
                            -0.49999999999999994,
                            4503599627370495.5 / 4096,
                            1e12 + 0.5,
                            -(1e12 + 0.5),
                            std::nextafter(0.5, 0.0),
                            std::nextafter(-0.5, 0.0),
                            static_cast<double>(wire::kMaxLevel) - 0.5,
                            -static_cast<double>(wire::kMaxLevel) + 0.5};
  std::mt19937 rng(9);
  for (int n = 0; n < 100000; ++n)
    xs.push_back(std::uniform_real_distribution<double>(-1e6, 1e6)(rng) / (1 << (rng() % 20)));
  for (int half = -4000; half <= 4000; ++half) xs.push_back(half * 0.5);  // every tie near 0
  for (double x : xs) {
    std::int64_t expected = 0;
    ASSERT_TRUE(spec_round(x, expected)) << x;
    std::int64_t got = 0;
    ASSERT_TRUE(round_level(x, got)) << x;
    ASSERT_EQ(got, expected) << std::hexfloat << x;
    ASSERT_EQ(round_in_range(x), expected) << std::hexfloat << x;
  }
  std::int64_t out = 0;
  EXPECT_FALSE(round_level(static_cast<double>(wire::kMaxLevel), out));
  EXPECT_FALSE(round_level(-static_cast<double>(wire::kMaxLevel), out));
  EXPECT_FALSE(round_level(std::nan(""), out));
  EXPECT_TRUE(round_level(static_cast<double>(wire::kMaxLevel) - 1, out));
  EXPECT_EQ(out, wire::kMaxLevel - 1);
}

}  // namespace
}  // namespace fapx::codec

namespace fapx::codec {
namespace {

// One decoding path's view of a packet, frame after frame.
struct PathState {
  CodingState state;
  FrameSyntax syntax;
  ElementTally tally;
  std::array<std::int64_t, kFapCount> level{};
  std::array<std::int64_t, kFapCount> motion{};
};

void expect_same_frame(const CodingParams& params, const PathState& a, const PathState& b,
                       const std::string& where) {
  ASSERT_EQ(a.syntax.frame_number, b.syntax.frame_number) << where;
  ASSERT_EQ(a.syntax.mask, b.syntax.mask) << where;
  if (a.syntax.mask[0]) {
    ASSERT_EQ(a.syntax.viseme, b.syntax.viseme) << where;
  }
  if (a.syntax.mask[1]) {
    ASSERT_EQ(a.syntax.expression, b.syntax.expression) << where;
  }
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionSyntax& x = a.syntax.region[k];
    const RegionSyntax& y = b.syntax.region[k];
    ASSERT_EQ(x.active, y.active) << where << " region " << k;
    if (!x.active) continue;
    ASSERT_EQ(x.pattern, y.pattern) << where << " region " << k;
    ASSERT_EQ(x.rep, y.rep) << where << " region " << k;
    ASSERT_EQ(x.mode, y.mode) << where << " region " << k;
  }
  for (std::size_t i = 0; i < kFapCount; ++i) {
    if (a.syntax.mask[i]) {
      ASSERT_EQ(a.syntax.coded[i], b.syntax.coded[i]) << where << " FAP " << i + 1;
    }
  }
  ASSERT_EQ(a.tally.element, b.tally.element) << where;
  ASSERT_EQ(a.tally.region, b.tally.region) << where;
}

// Decodes every packet of the stream (payloads damaged by damage_seed when nonzero) both
// ways; returns the frames decoded and counts the packets that failed.
long compare_decoding_paths(const std::vector<std::uint8_t>& stream, const Codebook& codebook,
                            std::uint32_t damage_seed, long& failed_packets) {
  const HeaderParse header = parse_stream_header(stream);
  EXPECT_EQ(header.status, ParseStatus::kOk);
  if (header.status != ParseStatus::kOk) return 0;
  const StreamHeader& h = header.header;
  const CodingParams params =
      make_coding_params(codebook, h.quant_mode, h.fap_quant, h.max_error, h.patterns_only(),
                         h.fap_mask, "t", h.region_quant);
  std::mt19937 rng(damage_seed);
  PathState reference, fast;
  for (PathState* path : {&reference, &fast}) {
    path->syntax.region.assign(params.regions.size(), RegionSyntax{});
    path->tally.region.assign(params.regions.size() + 1, 0);
  }
  long frames = 0;
  std::size_t pos = header.size;
  while (pos < stream.size()) {
    const HeaderParse copy =
        parse_stream_header(std::span<const std::uint8_t>(stream).subspan(pos));
    if (copy.status == ParseStatus::kOk) {  // a copy of the header (spec 9.2)
      pos += copy.size;
      continue;
    }
    const PacketParse packet =
        parse_packet(std::span<const std::uint8_t>(stream).subspan(pos), h.intra_period);
    EXPECT_EQ(packet.status, ParseStatus::kOk) << "byte " << pos;
    if (packet.status != ParseStatus::kOk) break;
    pos += packet.packet.size;
    std::vector<std::uint8_t> payload(packet.packet.payload.begin(), packet.packet.payload.end());
    if (damage_seed % 2 == 1 && !payload.empty()) {
      for (int flips = 1 + static_cast<int>(rng() % 3); flips > 0; --flips)
        payload[rng() % payload.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    } else if (damage_seed != 0) {
      // Noise in place of the payload: long unary runs, values beyond any limit.
      for (std::uint8_t& byte : payload) byte = static_cast<std::uint8_t>(rng() | rng());
    }
    for (PathState* path : {&reference, &fast}) {
      path->state.reset(params);
      path->state.packet_first_frame = static_cast<std::int64_t>(packet.packet.first_frame);
    }
    DecodeSide<true> side{RangeDecoder(payload.data(), payload.data() + payload.size())};
    DecodeSide<false> fast_side{side.rc};
    bool packet_failed = false;
    for (std::uint32_t f = 0; f < packet.packet.frame_count; ++f) {
      const std::string where =
          "packet at byte " + std::to_string(pos) + " frame " + std::to_string(f);
      const bool reference_good =
          code_frame(side, params, reference.state, reference.syntax, reference.tally);
      const ElementTally untouched = fast.tally;
      const bool good = code_frame(fast_side, params, fast.state, fast.syntax, fast.tally);
      EXPECT_EQ(good, reference_good) << where;
      EXPECT_TRUE(fast_side.rc == side.rc) << where;
      // Without a tally, code_frame() leaves it alone.
      EXPECT_EQ(fast.tally.element, untouched.element) << where;
      EXPECT_EQ(fast.tally.region, untouched.region) << where;
      fast.tally = reference.tally;
      expect_same_frame(params, reference, fast, where);
      packet_failed = !good;
      if (::testing::Test::HasFatalFailure() || !good) break;
      const bool in_range = reconstruct_levels(params, reference.state, reference.syntax,
                                               reference.level, reference.motion);
      EXPECT_EQ(reconstruct_levels(params, fast.state, fast.syntax, fast.level, fast.motion),
                in_range)
          << where;
      packet_failed = !in_range;
      if (!in_range) break;
      advance_state(params, reference.state, reference.syntax, reference.level, reference.motion);
      advance_state(params, fast.state, fast.syntax, fast.level, fast.motion);
      ++frames;
      packet_failed = f + 1 == packet.packet.frame_count && side.rc.corrupt();
    }
    failed_packets += packet_failed;
    if (::testing::Test::HasFatalFailure()) break;
  }
  return frames;
}

using PathCase = testing::CodingCase;

std::vector<PathCase> path_cases() { return testing::coding_cases(120, 10); }

// Track with FAPs that leave and come back (holed masks, mask changes, frame jumps).
Track holed(Track track) {
  std::mt19937 rng(9);
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    if (f % 9 == 4)
      for (int fap : {4, 5, 33, 48, 60}) track.frames[f].clear(fap);
    if (f % 13 == 6) track.frames[f].mask.reset(0);
    track.frame_numbers.push_back(static_cast<long>(f + (f > 50 ? 3 : 0)));
  }
  return track;
}

TEST(CodeFrame, DecodesTheSameWithAndWithoutTallyOnEncodedStreams) {
  for (const Codebook& codebook : {fapx::testing::hand_codebook(), default_codebook()}) {
    for (const PathCase& c : path_cases()) {
      for (bool with_holes : {false, true}) {
        Track track = testing::synth_track(c.synth);
        if (with_holes) track = holed(std::move(track));
        const std::vector<std::uint8_t> stream = encode_track(track, codebook, c.options);
        long failed = 0;
        EXPECT_EQ(compare_decoding_paths(stream, codebook, 0, failed),
                  static_cast<long>(track.frames.size()))
            << codebook.description << " quant " << c.options.quant;
        EXPECT_EQ(failed, 0);
        if (HasFatalFailure()) return;
      }
    }
  }
}

TEST(CodeFrame, DecodesTheSameWithAndWithoutTallyOnDamagedPayloads) {
  long failed = 0;
  long frames = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    const PathCase c = path_cases()[seed % path_cases().size()];
    Track track = holed(testing::synth_track(c.synth));
    const Codebook codebook = seed % 2 ? default_codebook() : fapx::testing::hand_codebook();
    frames +=
        compare_decoding_paths(encode_track(track, codebook, c.options), codebook, seed, failed);
    if (HasFatalFailure()) return;
  }
  // The damaged payloads decode (the CRC, not the syntax, is what catches most damage).
  EXPECT_GT(frames, 1000);
}

// A viseme field beyond int: the frame is damaged, with and without a tally.
TEST(DecodeFrame, HighLevelFieldBeyondIntIsDamageOnBothPaths) {
  std::bitset<kFapCount> mask;
  mask.set(0);
  mask.set(3);
  const CodingParams params =
      make_coding_params(default_codebook(), wire::kQuantModeFapQuant, 1, 0, false, mask, "t");
  for (const std::int64_t field : {std::int64_t{1} << 31, -(std::int64_t{1} << 31) - 1,
                                   std::int64_t{INT32_MAX}, std::int64_t{INT32_MIN}}) {
    CodingState encoder;
    encoder.reset(params);
    std::vector<std::uint8_t> payload;
    RangeEncoder rc(payload);
    encode_int(rc, encoder.models.frame_number_intra, 0);
    rc.encode(encoder.models.mask_as_header, 1);
    encode_int(rc, encoder.models.viseme_field[0], field);
    for (int j = 0; j < 40; ++j) rc.encode_bypass(j & 1);
    rc.finish();
    const bool fits = field <= INT32_MAX && field >= INT32_MIN;
    PathState reference, fast;
    for (PathState* path : {&reference, &fast}) {
      path->state.reset(params);
      path->syntax.region.assign(params.regions.size(), RegionSyntax{});
      path->tally.region.assign(params.regions.size() + 1, 0);
    }
    DecodeSide<true> side{RangeDecoder(payload.data(), payload.data() + payload.size())};
    DecodeSide<false> fast_side{side.rc};
    EXPECT_EQ(code_frame(side, params, reference.state, reference.syntax, reference.tally), fits)
        << field;
    EXPECT_EQ(code_frame(fast_side, params, fast.state, fast.syntax, fast.tally), fits) << field;
    EXPECT_TRUE(fast_side.rc == side.rc);
    fast.tally = reference.tally;
    expect_same_frame(params, reference, fast, "field " + std::to_string(field));
    EXPECT_EQ(fast.syntax.viseme.select1, fits ? static_cast<int>(field) : 0);
  }
}

}  // namespace
}  // namespace fapx::codec

// reconstruct_levels() and advance_state() against a literal transcription of the decoding
// process (spec/bitstream.md section 8, the per-FAP loops as first written), on random
// frames: full and holed masks, every residual mode, FAPs that join and leave, values at
// and beyond the 2^40 level limit. The fast paths of the library must give the same levels,
// the same damage verdicts and the same state, frame after frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "codec/frame_syntax.h"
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
    ASSERT_EQ(round_known_in_range(x), expected) << std::hexfloat << x;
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

// The frame layer of .fapx payloads (spec/bitstream.md, "frame()", "region()",
// "residual()"), shared by encoder and decoder: the coding parameters derived from the
// stream header and the codebook, the context models, the state carried from frame to
// frame inside a packet, and code_frame(), the one description of the frame syntax that
// both directions run (the encoder with the values filled in, the decoder filling them).
#pragma once

#include <array>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/int_coder.h"
#include "codec/range_coder.h"
#include "codec/wire.h"
#include "core/frame.h"
#include "patterns/codebook.h"

namespace fapx::codec {

inline constexpr std::size_t fap_index(int fap) { return static_cast<std::size_t>(fap - 1); }
// Residual models are shared by the FAPs of one MPEG-4 group (slot = group 1..10): short
// packets learn shared statistics faster than per-FAP ones (measured: 3% fewer bits).
inline constexpr std::size_t kModelSlots = 11;
inline const std::array<std::uint8_t, kFapCount> kModelSlot = [] {
  std::array<std::uint8_t, kFapCount> slots{};
  for (const FapGroup& g : kFapGroups)
    for (int fap = g.first_fap; fap <= g.last_fap; ++fap)
      slots[static_cast<std::size_t>(fap - 1)] = static_cast<std::uint8_t>(g.number);
  return slots;
}();
inline std::size_t model_slot(std::size_t i) { return kModelSlot[i]; }

// One pattern as the codec uses it: prediction of FAP i in quantiser levels is
// round(ratio[i] x rep_level), ratio = alpha_i x step[rep FAP] / step[FAP i] (Eq. 6).
struct PatternTable {
  int rep_fap = 0;
  std::vector<double> ratio;  // one per FAP of the region (RegionTable::faps order)
  double norm2 = 0;           // sum of ratio^2 in that order: the encoder's full-mask projection
  // max |ratio| (+inf when a ratio is not finite): |max_ratio x R| < 2^40 proves every
  // round(ratio x R) of the pattern in range at once (binary64 products are monotonic).
  double max_ratio = 0;
};

struct RegionTable {
  std::string name;
  std::vector<int> faps;            // the FAPs this region owns (a FAP belongs to its first region)
  std::vector<std::uint8_t> index;  // fap_index() of each of faps
  std::vector<PatternTable> patterns;
  int tree_bits = 0;               // ceil(log2(patterns.size()))
  std::bitset<kFapCount> fap_set;  // the same FAPs as a mask
};

struct RegionModels {
  std::vector<BitModel> pattern_tree;  // [previous pattern + 1][tree node]
  std::vector<IntModel> rep_intra;     // [pattern]: priors from the pattern's rep range
  IntModel rep_delta;
  std::array<BitModel, 4> mode_coded{};     // [previous mode + 1]
  std::array<BitModel, 4> mode_temporal{};  // [previous mode + 1]
};

inline constexpr int kPlainContexts = 3;  // min(|previous delta|, 2)

// CodingState::reset() copies these field by field (codec/frame_syntax.cpp): a new field
// must be copied there too (tests/codec/recon_test.cpp checks the copy).
struct Models {
  BitModel frame_number_next;
  IntModel frame_number_intra;  // frame_number - the packet's first_frame
  IntModel frame_number_jump;
  BitModel mask_as_header;
  BitModel mask_same;
  std::array<BitModel, kFapCount> mask_bit{};
  std::array<BitModel, kFapCount> mask_change{};
  BitModel viseme_same;
  BitModel expression_same;
  std::array<IntModel, kVisemeFieldCount> viseme_field{};
  std::array<IntModel, kExpressionFieldCount> expression_field{};
  std::vector<RegionModels> region;
  // [fap][spatial, temporal][min(|previous coded value|, 2)]
  std::array<std::array<std::array<IntModel, kPlainContexts>, 2>, kModelSlots> residual{};
  std::array<IntModel, kFapCount> plain_intra{};
  std::array<std::array<IntModel, kPlainContexts>, kFapCount> plain_delta{};
};

// Everything both sides derive from the stream header and the codebook.
struct CodingParams {
  std::array<double, kFapCount> step{};  // quantiser step per low-level FAP, FAPU
  bool patterns_only = false;
  std::bitset<kFapCount> header_mask;
  std::vector<RegionTable> regions;
  std::array<int, kFapCount> region_of{};      // region index, -1: coded as a plain FAP
  std::vector<std::uint8_t> plain;             // fap_index() of the low-level FAPs of no region
  std::array<std::uint8_t, kFapCount> slot{};  // region_of + 1 (0: plain)
  Models initial;                              // models at the start of every packet
};

// quant_mode, fap_quant, max_error as in the stream header. Throws fapx::Error naming
// source when the codebook cannot be used (bad FAP numbers, sizes, non-finite alphas).
// region_quant (2.3): when not 0, the FAPs of the codebook's regions (those with patterns)
// have the steps of fap_quant = region_quant, the other FAPs those of fap_quant.
CodingParams make_coding_params(const Codebook& codebook, int quant_mode, int fap_quant,
                                double max_error, bool patterns_only,
                                const std::bitset<kFapCount>& header_mask,
                                const std::string& source, int region_quant = 0);

// The quantiser step of a low-level FAP.
double quant_step(int fap, int quant_mode, int fap_quant, double max_error);

struct RegionSyntax {
  bool active = false;
  int pattern = 0;
  std::int64_t rep = 0;  // rep_level
  int mode = wire::kResidualNone;
};

struct FrameSyntax {
  long frame_number = 0;
  std::bitset<kFapCount> mask;
  Viseme viseme;
  Expression expression;
  std::vector<RegionSyntax> region;
  // Per FAP: the residual (region FAPs) or the level / level delta (plain FAPs).
  std::array<std::int64_t, kFapCount> coded{};
};

struct CodingState {
  bool have_prev = false;  // false on the first (intra) frame of a packet
  long prev_frame_number = 0;
  // The packet's first_frame: the intra frame's frame_number is coded against it. Set by
  // the caller after reset() (it comes from the packet framing, not from the models).
  std::int64_t packet_first_frame = 0;
  std::bitset<kFapCount> prev_mask;
  std::array<std::int64_t, kFapCount> prev_present{};  // prev_mask, 0 or 1 per FAP
  std::array<std::int64_t, kFapCount> prev_level{};
  std::array<std::uint8_t, kFapCount> prev_delta_ctx{};
  Viseme prev_viseme;
  Expression prev_expression;
  std::vector<int> prev_pattern;  // -1: none yet
  std::vector<std::int64_t> prev_rep;
  std::vector<int> prev_mode;  // -1: none yet
  // Backward-adaptive velocity (spec "Prediction"): per FAP the change of the previous
  // frame that the pattern motion did not explain, and decayed sums of how wrong "no
  // further change" and "the same change again" would have been. No bits are spent: both
  // sides compute them from decoded levels.
  std::array<std::int64_t, kFapCount> last_change{};
  std::array<std::int64_t, kFapCount> have_change{};  // 0 or 1
  std::array<std::uint64_t, kFapCount> err_hold{};
  std::array<std::uint64_t, kFapCount> err_velocity{};
  // The velocity term of the next frame's temporal prediction, kept by advance_state()
  // (the test on the error sums is made once per frame, where they are updated).
  std::array<std::int64_t, kFapCount> next_velocity{};
  std::vector<std::int64_t> rep_last_change;  // the same for each region's rep_level
  std::vector<char> rep_have_change;
  std::vector<std::uint64_t> rep_err_hold;
  std::vector<std::uint64_t> rep_err_velocity;
  std::vector<std::int64_t> rep_next_velocity;
  Models models;

  void reset(const CodingParams& params);
};

// The velocity term of the temporal predictions of FAP index i and of region k's rep_level:
// the previous change when there is one and E_vel < E_hold, else 0 (spec "Velocity").
inline std::int64_t velocity(const CodingState& state, std::size_t i) {
  return state.next_velocity[i];
}
inline std::int64_t rep_velocity(const CodingState& state, std::size_t k) {
  return state.rep_next_velocity[k];
}
// rep_level predicted for an inter frame.
inline std::int64_t rep_prediction(const CodingState& state, std::size_t k) {
  return state.prev_rep[k] + rep_velocity(state, k);
}

// The decayed sum of absolute prediction errors of the velocity rule (spec "Velocity"): a
// window of about 4 frames, each error capped at 2^20, so a sum stays below 2^23.
inline std::int64_t decayed_error(std::int64_t sum, std::int64_t error) {
  const std::int64_t magnitude = error < 0 ? -error : error;
  return sum - (sum >> 2) + (magnitude < (1 << 20) ? magnitude : (1 << 20));
}

// Bits per syntax element and per region, in 1/256 bit.
struct ElementTally {
  std::array<std::uint64_t, kSyntaxElementCount> element{};
  std::vector<std::uint64_t> region;  // codebook regions, then the plain FAPs
};

inline bool region_active(const RegionTable& region, const std::bitset<kFapCount>& mask) {
  return (region.fap_set & mask).any();
}

// round(x) (half away from zero) for |x| < 2^40. x + copysign(0.5, x) is the spec's
// trunc(x + 0.5) for x >= 0 and, negated exactly, its 0.5 - x otherwise: the same binary64
// sum, so truncating it gives the spec's value, without a branch or select on the sign.
inline std::int64_t round_in_range(double x) {
  return static_cast<std::int64_t>(x + std::copysign(0.5, x));
}

// round(x) as a level, false when x is beyond what a level may be.
inline bool round_level(double x, std::int64_t& out) {
  if (!(std::fabs(x) < static_cast<double>(wire::kMaxLevel))) return false;
  out = round_in_range(x);
  return true;
}

// The level of every masked low-level FAP of the frame from its syntax; false when the
// syntax asks for a level out of range (a damaged stream).
// motion: per region FAP the pattern's share of the change since the previous frame.
bool reconstruct_levels(const CodingParams& params, const CodingState& state,
                        const FrameSyntax& frame, std::array<std::int64_t, kFapCount>& level,
                        std::array<std::int64_t, kFapCount>& motion);
// out[i] = level[i] x step[i] where present[i] (1), else 0, for the low-level FAPs: the
// decoded values in FAPU (spec 8), the same binary64 products as one by one.
void levels_to_fapu(const std::array<std::int64_t, kFapCount>& level,
                    const std::array<std::int64_t, kFapCount>& present,
                    const std::array<double, kFapCount>& step, std::array<double, kFapCount>& out);
// Carries the frame into the state for the next frame.
void advance_state(const CodingParams& params, CodingState& state, const FrameSyntax& frame,
                   const std::array<std::int64_t, kFapCount>& level,
                   const std::array<std::int64_t, kFapCount>& motion);

// code_frame()'s two directions. A Side owns its coder: code_frame() codes the bins of the
// regions and plain FAPs on a local copy of the Side, which no store of a decoded value or
// of the tally can alias, so the coder's state stays in registers (through a reference it
// would be reloaded after every such store). data_bit() is a bin whose value feeds data,
// never control flow.
struct EncodeSide {
  RangeEncoder rc;
  [[gnu::always_inline]] void bit(BitModel& model, int& bit) { rc.encode(model, bit); }
  [[gnu::always_inline]] void data_bit(BitModel& model, int& bit) { rc.encode(model, bit); }
  [[gnu::always_inline]] void integer(IntModel& model, std::int64_t& value) {
    encode_int(rc, model, value);
  }
  [[gnu::always_inline]] void small(IntModel& model, int& value) { encode_int(rc, model, value); }
  std::uint64_t tell() const { return rc.tell_q8(); }
};

// Tally: whether code_frame() keeps the tally (the decoder without element stats does not,
// and then never computes a tell()).
template <bool Tally>
struct DecodeSide {
  static constexpr bool kKeepsTally = Tally;
  RangeDecoder rc;
  bool bad = false;  // a high-level field beyond int (damage)
  [[gnu::always_inline]] void bit(BitModel& model, int& bit) { bit = rc.decode(model); }
  [[gnu::always_inline]] void data_bit(BitModel& model, int& bit) { bit = rc.decode_data(model); }
  [[gnu::always_inline]] void integer(IntModel& model, std::int64_t& value) {
    value = decode_int(rc, model);
  }
  // High-level fields are ints in the data model: a decoded value beyond int is damage.
  [[gnu::always_inline]] void small(IntModel& model, int& value) {
    const std::int64_t v = decode_int(rc, model);
    const bool fits = v >= INT32_MIN && v <= INT32_MAX;
    bad |= !fits;
    value = fits ? static_cast<int>(v) : 0;
  }
  std::uint64_t tell() const { return rc.tell_q8(); }
};

template <class Side>
[[gnu::always_inline]] inline void code_pattern_index(Side& side, RegionModels& models,
                                                      const RegionTable& region, int prev_ctx,
                                                      int& pattern) {
  const int n = static_cast<int>(region.patterns.size());
  if (n <= 1) {
    pattern = 0;
    return;
  }
  const int bits = region.tree_bits;
  const std::size_t row = static_cast<std::size_t>(prev_ctx) << bits;
  int value = 0;
  for (int depth = 0; depth < bits; ++depth) {
    const int remaining = bits - depth - 1;
    int bit = 0;
    if ((((value << 1) | 1) << remaining) < n) {  // else the 1 branch holds no pattern
      bit = (pattern >> remaining) & 1;
      const int node = (1 << depth) | value;
      side.data_bit(models.pattern_tree[row + static_cast<std::size_t>(node)], bit);
    }
    value = (value << 1) | bit;
  }
  pattern = value;
}

inline std::uint32_t pattern_index_cost_q8(const RegionModels& models, const RegionTable& region,
                                           int prev_ctx, int pattern) {
  const int n = static_cast<int>(region.patterns.size());
  if (n <= 1) return 0;
  const int bits = region.tree_bits;
  const std::size_t row = static_cast<std::size_t>(prev_ctx) << bits;
  std::uint32_t cost = 0;
  int value = 0;
  for (int depth = 0; depth < bits; ++depth) {
    const int remaining = bits - depth - 1;
    int bit = 0;
    if ((((value << 1) | 1) << remaining) < n) {
      bit = (pattern >> remaining) & 1;
      const int node = (1 << depth) | value;
      cost += bit_cost_q8(models.pattern_tree[row + static_cast<std::size_t>(node)], bit);
    }
    value = (value << 1) | bit;
  }
  return cost;
}

// The integers of once a frame (frame header, high-level FAPs), out of line on the
// caller's Side: small code, where inlining buys nothing.
template <class Side>
[[gnu::noinline]] void integer_out_of_line(Side& side, IntModel& model, std::int64_t& value) {
  side.integer(model, value);
}
template <class Side>
[[gnu::noinline]] void small_out_of_line(Side& side, IntModel& model, int& value) {
  side.small(model, value);
}

// A Side may declare `static constexpr bool kKeepsTally = false;`: code_frame then leaves
// the tally alone (and never calls its tell()).
template <class Side>
constexpr bool keeps_tally() {
  if constexpr (requires { Side::kKeepsTally; }) {
    return Side::kKeepsTally;
  } else {
    return true;
  }
}

// frame(): the syntax of one frame, in spec order, for both directions: the encoder with
// frame filled in, the decoder filling it. Returns false on a syntax error (decoder).
template <class Side>
bool code_frame(Side& coder, const CodingParams& params, CodingState& state, FrameSyntax& frame,
                ElementTally& tally) {
  Models& m = state.models;
  const bool intra = !state.have_prev;
  auto account = [&](const Side& at, SyntaxElement element, std::size_t region,
                     std::uint64_t& mark) {
    if constexpr (!keeps_tally<Side>()) return;
    const std::uint64_t now = at.tell();
    tally.element[static_cast<std::size_t>(element)] += now - mark;
    if (region != SIZE_MAX) tally.region[region] += now - mark;
    mark = now;
  };
  std::uint64_t mark = 0;
  if constexpr (keeps_tally<Side>()) mark = coder.tell();

  // frame_header(): frame number and mask.
  if (intra) {
    std::int64_t offset = static_cast<std::int64_t>(frame.frame_number) - state.packet_first_frame;
    integer_out_of_line(coder, m.frame_number_intra, offset);
    frame.frame_number = static_cast<long>(state.packet_first_frame + offset);
    int as_header = frame.mask == params.header_mask;
    coder.bit(m.mask_as_header, as_header);
    if (as_header) {
      frame.mask = params.header_mask;
    } else {
      for (int fap = 1; fap <= kFapCount; ++fap) {
        int present = frame.mask.test(fap_index(fap));
        coder.bit(m.mask_bit[fap_index(fap)], present);
        frame.mask.set(fap_index(fap), present != 0);
      }
    }
  } else {
    int next = frame.frame_number == state.prev_frame_number + 1;
    coder.bit(m.frame_number_next, next);
    if (next) {
      frame.frame_number = state.prev_frame_number + 1;
    } else {
      std::int64_t jump = static_cast<std::int64_t>(frame.frame_number) - state.prev_frame_number;
      integer_out_of_line(coder, m.frame_number_jump, jump);
      frame.frame_number = static_cast<long>(state.prev_frame_number + jump);
    }
    int same = frame.mask == state.prev_mask;
    coder.bit(m.mask_same, same);
    if (same) {
      frame.mask = state.prev_mask;
    } else {
      for (int fap = 1; fap <= kFapCount; ++fap) {
        int changed = frame.mask.test(fap_index(fap)) != state.prev_mask.test(fap_index(fap));
        coder.bit(m.mask_change[fap_index(fap)], changed);
        frame.mask.set(fap_index(fap), state.prev_mask.test(fap_index(fap)) != (changed != 0));
      }
    }
  }
  account(coder, SyntaxElement::kFrameHeader, SIZE_MAX, mark);

  // high_level(): FAPs 1 and 2, lossless.
  if (frame.mask.test(0)) {
    int same = !intra && state.prev_mask.test(0) && frame.viseme == state.prev_viseme;
    if (!intra && state.prev_mask.test(0)) coder.bit(m.viseme_same, same);
    if (same) {
      frame.viseme = state.prev_viseme;
    } else {
      small_out_of_line(coder, m.viseme_field[0], frame.viseme.select1);
      small_out_of_line(coder, m.viseme_field[1], frame.viseme.select2);
      small_out_of_line(coder, m.viseme_field[2], frame.viseme.blend);
      small_out_of_line(coder, m.viseme_field[3], frame.viseme.def);
    }
  }
  if (frame.mask.test(1)) {
    int same = !intra && state.prev_mask.test(1) && frame.expression == state.prev_expression;
    if (!intra && state.prev_mask.test(1)) coder.bit(m.expression_same, same);
    if (same) {
      frame.expression = state.prev_expression;
    } else {
      small_out_of_line(coder, m.expression_field[0], frame.expression.select1);
      small_out_of_line(coder, m.expression_field[1], frame.expression.intensity1);
      small_out_of_line(coder, m.expression_field[2], frame.expression.select2);
      small_out_of_line(coder, m.expression_field[3], frame.expression.intensity2);
      small_out_of_line(coder, m.expression_field[4], frame.expression.init_face);
      small_out_of_line(coder, m.expression_field[5], frame.expression.def);
    }
  }
  account(coder, SyntaxElement::kHighLevel, SIZE_MAX, mark);

  // The bins of the frame on the local copy of the Side (above), written back at the end.
  Side side = coder;
  // region(): per codebook region with a masked FAP.
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionTable& region = params.regions[k];
    RegionSyntax& rs = frame.region[k];
    rs.active = region_active(region, frame.mask);
    if (!rs.active) continue;
    RegionModels& rm = m.region[k];
    code_pattern_index(side, rm, region, state.prev_pattern[k] + 1, rs.pattern);
    account(side, SyntaxElement::kPatternIndex, k, mark);
    if (intra) {
      side.integer(rm.rep_intra[static_cast<std::size_t>(rs.pattern)], rs.rep);
    } else {
      const std::int64_t predicted = rep_prediction(state, k);
      std::int64_t delta = rs.rep - predicted;
      side.integer(rm.rep_delta, delta);
      rs.rep = predicted + delta;
    }
    account(side, SyntaxElement::kRepValue, k, mark);
    if (params.patterns_only) {
      rs.mode = wire::kResidualNone;
      continue;
    }
    const std::size_t mode_ctx = static_cast<std::size_t>(state.prev_mode[k] + 1);
    int coded = rs.mode != wire::kResidualNone;
    side.bit(rm.mode_coded[mode_ctx], coded);
    if (!coded) {
      rs.mode = wire::kResidualNone;
    } else if (intra) {
      rs.mode = wire::kResidualSpatial;
    } else {
      int temporal = rs.mode == wire::kResidualTemporal;
      side.bit(rm.mode_temporal[mode_ctx], temporal);
      rs.mode = temporal ? wire::kResidualTemporal : wire::kResidualSpatial;
    }
    account(side, SyntaxElement::kResidualMode, k, mark);
    if (rs.mode == wire::kResidualNone) continue;
    // residual(): one integer per masked FAP of the region.
    const std::size_t which = rs.mode == wire::kResidualTemporal ? 1 : 0;
    // Most regions have every FAP masked: then the loop tests no mask bit.
    const bool whole = (region.fap_set & ~frame.mask).none();
    for (const std::size_t i : region.index) {
      if (!whole && !frame.mask[i]) continue;
      side.integer(m.residual[model_slot(i)][which][state.prev_delta_ctx[i]], frame.coded[i]);
    }
    account(side, SyntaxElement::kResidual, k, mark);
  }

  // plain_faps(): every other masked low-level FAP, predicted from the previous frame.
  for (const std::size_t i : params.plain) {
    if (!frame.mask[i]) continue;
    if (!intra && state.prev_mask[i]) {
      side.integer(m.plain_delta[i][state.prev_delta_ctx[i]], frame.coded[i]);
    } else {
      side.integer(m.plain_intra[i], frame.coded[i]);
    }
  }
  account(side, SyntaxElement::kPlainFap, params.regions.size(), mark);
  coder = side;
  if constexpr (requires { side.bad; }) return !side.bad;
  return true;
}

}  // namespace fapx::codec

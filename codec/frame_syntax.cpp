#include "codec/frame_syntax.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "codec/model_priors.h"
#include "core/error.h"

namespace fapx::codec {

double quant_step(int fap, int quant_mode, int fap_quant, double max_error) {
  if (quant_mode == wire::kQuantModeMaxError) return 2.0 * max_error;
  if (fap_quant == 0) return 1.0;
  return static_cast<double>(fap_info(fap).quant_step) * fap_quant;
}

namespace {

int tree_bits_for(std::size_t n) {
  int bits = 0;
  while ((std::size_t{1} << bits) < n) ++bits;
  return bits;
}

// Priors of the pattern-index tree from counts over the patterns (the codebook's
// training counts, or a row of its transition matrix).
void set_tree_priors(std::vector<BitModel>& tree, std::size_t row, int bits,
                     const std::vector<std::uint64_t>& counts) {
  const int n = static_cast<int>(counts.size());
  for (int depth = 0; depth < bits; ++depth) {
    const int remaining = bits - depth - 1;
    for (int value = 0; value < (1 << depth); ++value) {
      std::uint64_t zeros = 0;
      std::uint64_t ones = 0;
      for (int s = 0; s < n; ++s) {
        if ((s >> (remaining + 1)) != value) continue;
        ((s >> remaining) & 1 ? ones : zeros) += counts[static_cast<std::size_t>(s)];
      }
      const int node = (1 << depth) | value;
      tree[(row << bits) + static_cast<std::size_t>(node)] = model_from_counts(zeros, ones);
    }
  }
}

// How many integers of [a, b] lie in [lo, hi].
double overlap(std::int64_t a, std::int64_t b, std::int64_t lo, std::int64_t hi) {
  const std::int64_t from = std::max(a, lo);
  const std::int64_t to = std::min(b, hi);
  return to >= from ? static_cast<double>(to - from + 1) : 0.0;
}

// A model whose first use is priced by probabilities (the weight of 0 and of 1), with a
// pseudo-count of kRangePriorEvidence: certain-looking priors stay correctable.
inline constexpr double kRangePriorEvidence = 8.0;
BitModel model_from_weights(double zero, double one) {
  BitModel model;
  const double total = zero + one;
  const double p =
      total > 0 ? (zero * kRangePriorEvidence + 0.5) / (total * kRangePriorEvidence + 1.0) : 0.5;
  model.p0 =
      static_cast<std::uint16_t>(std::lround(std::clamp(p * kProbOne, 64.0, kProbOne - 64.0)));
  model.count = 4;
  return model;
}

// Priors of an intra rep_level for a pattern whose training reps spanned [lo, hi] levels:
// half the mass on 0 (neutral frames), the rest uniform over the range (measured: a quarter
// or a tenth on 0 cost more bits on the real tracks). The sign and the magnitude class of
// most patterns are then nearly known (spec 6.1).
IntModel int_model_for_range(std::int64_t lo, std::int64_t hi) {
  const double n = static_cast<double>(hi - lo + 1);
  const double uniform = 0.5 / n;
  const double zero = 0.5 + (lo <= 0 && hi >= 0 ? uniform : 0.0);
  const double negative = uniform * overlap(lo, hi, INT64_MIN / 2, -1);
  const double positive = uniform * overlap(lo, hi, 1, INT64_MAX / 2);
  // Mass of the magnitudes in [a, b], both signs.
  auto magnitude = [&](std::int64_t a, std::int64_t b) {
    return uniform * (overlap(a, b, std::max<std::int64_t>(lo, 1), hi) +
                      overlap(a, b, std::max<std::int64_t>(-hi, 1), -lo));
  };
  IntModel model;
  model.nonzero = model_from_weights(zero, negative + positive);
  model.negative = model_from_weights(positive, negative);
  for (int k = 0; k < kClassContexts; ++k) {
    const std::int64_t first = std::int64_t{1} << k;
    const double here = magnitude(first, 2 * first - 1);
    const double above = magnitude(2 * first, std::int64_t{1} << (wire::kMaxIntClass + 1));
    model.more[static_cast<std::size_t>(k)] = model_from_weights(here, above);
    if (k > 0) {
      const std::int64_t half = first + first / 2;
      model.mantissa_top[static_cast<std::size_t>(k)] =
          model_from_weights(magnitude(first, half - 1), magnitude(half, 2 * first - 1));
    }
  }
  return model;
}

// The integer models of residuals, plain FAPs and rep deltas start from kIntPriorP0 (trained,
// codec/model_priors.h), as young models (count kIntPriorCount): they settle on the
// track's own statistics fast (measured: counts 1 and 2 beat 3, 4, 6 on the real tracks).
inline constexpr std::uint8_t kIntPriorCount = 1;
// The binary models of kBitPriorP0 (residual modes, mask and frame-number flags): count 3
// (measured: 1, 3, 6 within 0.1 bits/frame of each other).
inline constexpr std::uint8_t kBitPriorCount = 3;
void set_bit_prior(BitModel& model, int family) {
  model.p0 = kBitPriorP0[static_cast<std::size_t>(family)];
  model.count = kBitPriorCount;
}
IntModel trained_prior(int family) {
  IntModel model;
  const auto& p0 = kIntPriorP0[static_cast<std::size_t>(family)];
  auto set = [&](BitModel& m, std::size_t node) {
    m.p0 = p0[node];
    m.count = kIntPriorCount;
  };
  set(model.nonzero, 0);
  set(model.negative, 1);
  for (std::size_t k = 0; k < kClassContexts; ++k) {
    set(model.more[k], 2 + k);
    set(model.mantissa_top[k], 18 + k);
  }
  return model;
}

}  // namespace

CodingParams make_coding_params(const Codebook& codebook, int quant_mode, int fap_quant,
                                double max_error, bool patterns_only,
                                const std::bitset<kFapCount>& header_mask,
                                const std::string& source, int region_quant) {
  CodingParams params;
  params.patterns_only = patterns_only;
  params.header_mask = header_mask;
  // The FAPs a region with patterns will own (checked below, region by region).
  std::bitset<kFapCount> in_region;
  for (const PatternRegion& r : codebook.regions)
    if (!r.patterns.empty())
      for (const int fap : r.faps)
        if (fap >= kFirstLowLevelFap && fap <= kFapCount) in_region.set(fap_index(fap));
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
    const bool coarse = region_quant != 0 && in_region.test(fap_index(fap));
    params.step[fap_index(fap)] =
        quant_step(fap, quant_mode, coarse ? region_quant : fap_quant, max_error);
  }
  params.region_of.fill(-1);
  for (auto& slot : params.initial.residual)
    for (std::size_t mode = 0; mode < 2; ++mode)
      for (std::size_t c = 0; c < kPlainContexts; ++c)
        slot[mode][c] = trained_prior(kPriorResidual + static_cast<int>(mode * kPlainContexts + c));
  set_bit_prior(params.initial.mask_as_header, kBitPriorMaskAsHeader);
  set_bit_prior(params.initial.mask_same, kBitPriorMaskSame);
  set_bit_prior(params.initial.frame_number_next, kBitPriorFrameNumberNext);
  for (std::size_t i = 0; i < kFapCount; ++i) {
    params.initial.plain_intra[i] = trained_prior(kPriorPlainIntra);
    for (std::size_t c = 0; c < kPlainContexts; ++c)
      params.initial.plain_delta[i][c] = trained_prior(kPriorPlainDelta + static_cast<int>(c));
  }

  if (codebook.regions.size() > wire::kMaxRegions)
    throw Error(source + ": " + std::to_string(codebook.regions.size()) +
                " regions; a .fapx stream codes at most " + std::to_string(wire::kMaxRegions) +
                " (the .fapp format allows more)");
  params.regions.resize(codebook.regions.size());
  params.initial.region.resize(codebook.regions.size());
  for (std::size_t k = 0; k < codebook.regions.size(); ++k) {
    const PatternRegion& in = codebook.regions[k];
    const std::string where =
        source + ": codebook region " + std::to_string(k) + " (" + in.name + ")";
    RegionTable& region = params.regions[k];
    region.name = in.name;
    if (in.patterns.size() > wire::kMaxPatternsPerRegion)
      throw Error(where + ": " + std::to_string(in.patterns.size()) +
                  " patterns; a .fapx stream codes at most " +
                  std::to_string(wire::kMaxPatternsPerRegion) +
                  " per region (the .fapp format "
                  "allows more)");
    for (int fap : in.faps) {
      if (fap < kFirstLowLevelFap || fap > kFapCount)
        throw Error(where + ": FAP " + std::to_string(fap) + " is not a low-level FAP (3..68)");
    }
    for (const MotionPattern& pattern : in.patterns) {
      if (pattern.alpha.size() != in.faps.size())
        throw Error(where + ": a pattern has " + std::to_string(pattern.alpha.size()) +
                    " alphas for " + std::to_string(in.faps.size()) + " FAPs");
      if (pattern.representative < 0 ||
          static_cast<std::size_t>(pattern.representative) >= in.faps.size())
        throw Error(where + ": pattern representative index out of range");
      for (double a : pattern.alpha) {
        if (!std::isfinite(a) || std::fabs(a) > 1000.0)
          throw Error(where + ": pattern alpha " + std::to_string(a) +
                      " is not a finite number in [-1000, 1000]");
      }
    }
    if (in.patterns.empty()) continue;  // nothing to predict with: its FAPs stay plain

    std::vector<std::size_t> own;  // indices into in.faps
    for (std::size_t j = 0; j < in.faps.size(); ++j) {
      const std::size_t i = fap_index(in.faps[j]);
      if (params.region_of[i] >= 0) continue;  // owned by an earlier region (or repeated)
      params.region_of[i] = static_cast<int>(k);
      own.push_back(j);
      region.faps.push_back(in.faps[j]);
      region.index.push_back(static_cast<std::uint8_t>(i));
      region.fap_set.set(i);
    }
    region.tree_bits = tree_bits_for(in.patterns.size());
    for (const MotionPattern& pattern : in.patterns) {
      PatternTable table;
      table.rep_fap = in.faps[static_cast<std::size_t>(pattern.representative)];
      const double rep_step = params.step[fap_index(table.rep_fap)];
      for (std::size_t j : own)
        table.ratio.push_back(pattern.alpha[j] * rep_step / params.step[fap_index(in.faps[j])]);
      for (double r : table.ratio) {
        table.norm2 += r * r;
        table.max_ratio = std::isfinite(r) ? std::max(table.max_ratio, std::fabs(r))
                                           : std::numeric_limits<double>::infinity();
      }
      region.patterns.push_back(std::move(table));
    }

    // Pattern-index priors: row 0 (no previous pattern) from the pattern counts, row
    // p + 1 from transitions[p] when the codebook has them.
    RegionModels& models = params.initial.region[k];
    const std::size_t n = in.patterns.size();
    for (std::size_t i = 0; i < 4; ++i) {
      set_bit_prior(models.mode_coded[i], kBitPriorModeCoded + static_cast<int>(i));
      set_bit_prior(models.mode_temporal[i], kBitPriorModeTemporal + static_cast<int>(i));
    }
    models.rep_delta = trained_prior(patterns_only ? kPriorRepDeltaPatternsOnly : kPriorRepDelta);
    // Intra rep_level priors from each pattern's range of representative values.
    for (std::size_t p = 0; p < n; ++p) {
      const MotionPattern& pattern = in.patterns[p];
      const double rep_step = params.step[fap_index(region.patterns[p].rep_fap)];
      auto to_level = [rep_step](double fapu) -> std::int64_t {
        const double level = fapu / rep_step;
        return std::isfinite(level) ? std::llround(std::clamp(level, -1e12, 1e12)) : 0;
      };
      const std::int64_t a = to_level(pattern.rep_min);
      const std::int64_t b = to_level(pattern.rep_max);
      models.rep_intra.push_back(int_model_for_range(std::min(a, b), std::max(a, b)));
    }
    models.pattern_tree.assign((n + 1) << region.tree_bits, BitModel{});
    std::vector<std::uint64_t> counts(n);
    for (std::size_t p = 0; p < n; ++p) counts[p] = in.patterns[p].count;
    set_tree_priors(models.pattern_tree, 0, region.tree_bits, counts);
    const bool have_transitions =
        in.transitions.size() == n &&
        std::all_of(in.transitions.begin(), in.transitions.end(),
                    [n](const std::vector<std::uint32_t>& row) { return row.size() == n; });
    for (std::size_t p = 0; p < n; ++p) {
      std::vector<std::uint64_t> row = counts;
      if (have_transitions) row.assign(in.transitions[p].begin(), in.transitions[p].end());
      set_tree_priors(models.pattern_tree, p + 1, region.tree_bits, row);
    }
  }
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap)
    if (params.region_of[fap_index(fap)] < 0)
      params.plain.push_back(static_cast<std::uint8_t>(fap_index(fap)));
  for (std::size_t i = 0; i < kFapCount; ++i)
    params.slot[i] = static_cast<std::uint8_t>(params.region_of[i] + 1);
  return params;
}

void CodingState::reset(const CodingParams& params) {
  have_prev = false;
  prev_frame_number = 0;
  prev_mask.reset();
  prev_present.fill(0);
  prev_level.fill(0);
  prev_delta_ctx.fill(1);
  prev_viseme = Viseme{};
  prev_expression = Expression{};
  prev_pattern.assign(params.regions.size(), -1);
  prev_rep.assign(params.regions.size(), 0);
  prev_mode.assign(params.regions.size(), -1);
  last_change.fill(0);
  have_change.fill(0);
  err_hold.fill(0);
  err_velocity.fill(0);
  next_velocity.fill(0);
  rep_last_change.assign(params.regions.size(), 0);
  rep_have_change.assign(params.regions.size(), 0);
  rep_err_hold.assign(params.regions.size(), 0);
  rep_err_velocity.assign(params.regions.size(), 0);
  rep_next_velocity.assign(params.regions.size(), 0);
  // models = params.initial, but of plain_intra and plain_delta only the plain FAPs' models,
  // the only ones the syntax reads (3 of 68 with the default codebook: the rest is 3/4 of
  // the 48 KB that a whole copy moved at every packet).
  const Models& initial = params.initial;
  models.frame_number_next = initial.frame_number_next;
  models.frame_number_intra = initial.frame_number_intra;
  models.frame_number_jump = initial.frame_number_jump;
  models.mask_as_header = initial.mask_as_header;
  models.mask_same = initial.mask_same;
  models.mask_bit = initial.mask_bit;
  models.mask_change = initial.mask_change;
  models.viseme_same = initial.viseme_same;
  models.expression_same = initial.expression_same;
  models.viseme_field = initial.viseme_field;
  models.expression_field = initial.expression_field;
  models.region = initial.region;
  models.residual = initial.residual;
  for (const std::size_t i : params.plain) {
    models.plain_intra[i] = initial.plain_intra[i];
    models.plain_delta[i] = initial.plain_delta[i];
  }
}

namespace {

// |level| <= kMaxLevel, as one unsigned comparison (no branch).
inline bool level_out_of_range(std::int64_t value) {
  return static_cast<std::uint64_t>(value + wire::kMaxLevel) >
         static_cast<std::uint64_t>(2 * wire::kMaxLevel);
}

// Decayed sum of absolute prediction errors (a window of about 4 frames), in place.
inline void track_error(std::uint64_t& sum, std::int64_t error) {
  sum = static_cast<std::uint64_t>(decayed_error(static_cast<std::int64_t>(sum), error));
}

}  // namespace

namespace {

// reconstruct_levels() region by region.

// A region whose FAPs are all masked (for mode temporal: masked in the previous frame too)
// and whose products ratio x R and ratio x (R - R') are known to be in range: one loop
// without branches per mode.
template <int Mode>
bool predict_region_fast(const RegionTable& region, const PatternTable& pattern, double rep,
                         double rep_motion, const CodingState& state, const FrameSyntax& frame,
                         std::array<std::int64_t, kFapCount>& level,
                         std::array<std::int64_t, kFapCount>& motion) {
  const std::uint8_t* index = region.index.data();
  const double* ratio = pattern.ratio.data();
  const std::size_t count = region.index.size();
  bool bad = false;
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t i = index[j];
    const std::int64_t moved = round_in_range(ratio[j] * rep_motion);
    std::int64_t value = 0;
    if constexpr (Mode == wire::kResidualTemporal) {
      value = state.prev_level[i] + moved + state.next_velocity[i] + frame.coded[i];
    } else if constexpr (Mode == wire::kResidualSpatial) {
      value = round_in_range(ratio[j] * rep) + frame.coded[i];
    } else {
      value = round_in_range(ratio[j] * rep);  // |round(x)| <= 2^40 when |x| < 2^40
    }
    if constexpr (Mode != wire::kResidualNone) bad |= level_out_of_range(value);
    motion[i] = moved;
    level[i] = value;
  }
  return !bad;
}

// Any mask, any values: every FAP tested and checked on its own.
bool predict_region_general(const RegionTable& region, const PatternTable& pattern,
                            const RegionSyntax& rs, double rep, double rep_motion,
                            const CodingState& state, const FrameSyntax& frame,
                            std::array<std::int64_t, kFapCount>& level,
                            std::array<std::int64_t, kFapCount>& motion) {
  const double* ratio = pattern.ratio.data();
  const bool temporal = rs.mode == wire::kResidualTemporal;
  const bool residual = rs.mode != wire::kResidualNone;
  bool bad = false;
  for (std::size_t j = 0; j < region.index.size(); ++j) {
    const std::size_t i = region.index[j];
    if (!frame.mask[i]) continue;
    std::int64_t moved = 0;
    std::int64_t spatial = 0;
    bad |= !round_level(ratio[j] * rep_motion, moved);
    const bool from_previous = temporal && state.prev_mask[i];
    // The spatial prediction is only checked where it is used.
    bad |= !round_level(ratio[j] * rep, spatial) && !from_previous;
    const std::int64_t prediction =
        from_previous ? state.prev_level[i] + moved + velocity(state, i) : spatial;
    const std::int64_t value = prediction + (residual ? frame.coded[i] : 0);
    bad |= level_out_of_range(value);
    motion[i] = moved;
    level[i] = value;
  }
  return !bad;
}

// Damage is collected in a flag and checked once per region: the checks never fire on a
// good stream, and the per-FAP work stays free of early exits. The common case (a region
// fully masked, values far from the limits) takes a loop specialised for its mode.
bool reconstruct_by_region(const CodingParams& params, const CodingState& state,
                           const FrameSyntax& frame, std::array<std::int64_t, kFapCount>& level,
                           std::array<std::int64_t, kFapCount>& motion) {
  const std::bitset<kFapCount> unmasked = ~frame.mask;
  const std::bitset<kFapCount> unmasked_before = ~state.prev_mask;
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionSyntax& rs = frame.region[k];
    if (!rs.active) continue;
    if (level_out_of_range(rs.rep)) return false;
    const RegionTable& region = params.regions[k];
    const PatternTable& pattern = region.patterns[static_cast<std::size_t>(rs.pattern)];
    const double rep = static_cast<double>(rs.rep);
    const double rep_motion = static_cast<double>(rs.rep - state.prev_rep[k]);
    const double limit = static_cast<double>(wire::kMaxLevel);
    const bool temporal = rs.mode == wire::kResidualTemporal;
    const bool fast = (region.fap_set & unmasked).none() &&
                      std::fabs(pattern.max_ratio * rep_motion) < limit &&
                      (temporal ? (region.fap_set & unmasked_before).none()
                                : std::fabs(pattern.max_ratio * rep) < limit);
    bool good = false;
    if (!fast) {
      good =
          predict_region_general(region, pattern, rs, rep, rep_motion, state, frame, level, motion);
    } else if (rs.mode == wire::kResidualNone) {
      good = predict_region_fast<wire::kResidualNone>(region, pattern, rep, rep_motion, state,
                                                      frame, level, motion);
    } else if (rs.mode == wire::kResidualSpatial) {
      good = predict_region_fast<wire::kResidualSpatial>(region, pattern, rep, rep_motion, state,
                                                         frame, level, motion);
    } else {
      good = predict_region_fast<wire::kResidualTemporal>(region, pattern, rep, rep_motion, state,
                                                          frame, level, motion);
    }
    if (!good) return false;
  }
  const bool intra = !state.have_prev;
  bool bad = false;
  for (const std::size_t i : params.plain) {
    if (!frame.mask[i]) continue;
    motion[i] = 0;
    const bool from_previous = !intra && state.prev_mask[i];
    const std::int64_t value =
        (from_previous ? state.prev_level[i] + velocity(state, i) : 0) + frame.coded[i];
    bad |= level_out_of_range(value);
    level[i] = value;
  }
  return !bad;
}

}  // namespace

namespace {

// The per-FAP part of advance_state() (spec "Velocity", contexts 6.3). The error sums stay
// below 2^23, so they compare as signed.
void advance_faps(const CodingParams& params, CodingState& state, const FrameSyntax& frame,
                  const std::bitset<kFapCount>& residual, const std::int64_t* __restrict level,
                  const std::int64_t* __restrict motion) {
  const bool inter = state.have_prev;
  // The state's arrays through local pointers: no store to one can change another.
  std::int64_t* __restrict prev_level = state.prev_level.data();
  std::int64_t* __restrict prev_present = state.prev_present.data();
  std::int64_t* __restrict last_change = state.last_change.data();
  std::int64_t* __restrict have_change = state.have_change.data();
  std::int64_t* __restrict next_velocity = state.next_velocity.data();
  std::uint64_t* __restrict err_hold = state.err_hold.data();
  std::uint64_t* __restrict err_velocity = state.err_velocity.data();
  std::uint8_t* __restrict delta_ctx = state.prev_delta_ctx.data();
  const std::int64_t* __restrict coded = frame.coded.data();
  const int* __restrict region_of = params.region_of.data();
  for (std::size_t i = fap_index(kFirstLowLevelFap); i < kFapCount; ++i) {
    if (!frame.mask[i]) {  // an absent FAP loses its previous change, keeps its level
      next_velocity[i] = 0;
      have_change[i] = 0;
      prev_present[i] = 0;
      continue;
    }
    // A FAP has a change to carry when it is masked in this frame and in the previous one.
    const bool both = inter && prev_present[i] != 0;
    const std::int64_t value = level[i];
    if (both) {
      const std::int64_t change = value - prev_level[i] - motion[i];
      const std::int64_t hold = decayed_error(static_cast<std::int64_t>(err_hold[i]), change);
      auto velocity_error = static_cast<std::int64_t>(err_velocity[i]);
      if (have_change[i]) velocity_error = decayed_error(velocity_error, change - last_change[i]);
      err_hold[i] = static_cast<std::uint64_t>(hold);
      err_velocity[i] = static_cast<std::uint64_t>(velocity_error);
      last_change[i] = change;
      next_velocity[i] = velocity_error < hold ? change : 0;
      have_change[i] = 1;
    } else {
      next_velocity[i] = 0;
      have_change[i] = 0;
    }
    prev_level[i] = value;
    prev_present[i] = 1;
    // Context c: |coded| capped at 2 after a region with residual, 0 after one without; for
    // plain FAPs the same after an inter delta, 1 after an intra value.
    const std::int64_t c = coded[i];
    const std::int64_t capped = std::min<std::int64_t>(c < 0 ? -c : c, kPlainContexts - 1);
    const bool plain = region_of[i] < 0;
    delta_ctx[i] =
        static_cast<std::uint8_t>(plain ? (both ? capped : 1) : (residual[i] ? capped : 0));
  }
}

// out[i] = level[i] x step[i] where present, else +0.
[[gnu::always_inline]] inline void levels_to_fapu_body(const std::int64_t* __restrict level,
                                                       const std::int64_t* __restrict present,
                                                       const double* __restrict step,
                                                       double* __restrict out) {
  // |level| <= 2^40 (reconstruct_levels checked it): level + 1.5 x 2^52 as the bits of a
  // binary64 is exactly level + 1.5 x 2^52, so subtracting that gives double(level) exactly,
  // with integer and double vector instructions (x86 has no int64-to-double vector before
  // AVX-512).
  constexpr double kMagic = 6755399441055744.0;  // 1.5 x 2^52
  const auto magic_bits = std::bit_cast<std::int64_t>(kMagic);
  for (std::size_t i = fap_index(kFirstLowLevelFap); i < kFapCount; ++i) {
    const double value = std::bit_cast<double>(level[i] + magic_bits) - kMagic;
    const auto bits = std::bit_cast<std::int64_t>(value * step[i]) & -present[i];
    out[i] = std::bit_cast<double>(bits);
  }
}

}  // namespace

// Damage ends the frame at once only for a rep_level out of range (checked while the
// regions' values are set); the rest is collected in one verdict.
bool reconstruct_levels(const CodingParams& params, const CodingState& state,
                        const FrameSyntax& frame, std::array<std::int64_t, kFapCount>& level,
                        std::array<std::int64_t, kFapCount>& motion) {
  return reconstruct_by_region(params, state, frame, level, motion);
}

void levels_to_fapu(const std::array<std::int64_t, kFapCount>& level,
                    const std::array<std::int64_t, kFapCount>& present,
                    const std::array<double, kFapCount>& step, std::array<double, kFapCount>& out) {
  levels_to_fapu_body(level.data(), present.data(), step.data(), out.data());
}

void advance_state(const CodingParams& params, CodingState& state, const FrameSyntax& frame,
                   const std::array<std::int64_t, kFapCount>& level,
                   const std::array<std::int64_t, kFapCount>& motion) {
  const bool intra = !state.have_prev;
  std::bitset<kFapCount> residual;  // the FAPs whose region has a residual this frame
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionSyntax& rs = frame.region[k];
    if (!rs.active) continue;
    if (rs.mode != wire::kResidualNone) residual |= params.regions[k].fap_set;
    if (!intra && state.prev_pattern[k] >= 0) {
      const std::int64_t change = rs.rep - state.prev_rep[k];
      track_error(state.rep_err_hold[k], change);
      if (state.rep_have_change[k])
        track_error(state.rep_err_velocity[k], change - state.rep_last_change[k]);
      state.rep_last_change[k] = change;
      state.rep_have_change[k] = 1;
    }
    const bool use =
        state.rep_have_change[k] != 0 && state.rep_err_velocity[k] < state.rep_err_hold[k];
    state.rep_next_velocity[k] = use ? state.rep_last_change[k] : 0;
    state.prev_pattern[k] = rs.pattern;
    state.prev_rep[k] = rs.rep;
    state.prev_mode[k] = rs.mode;
  }
  advance_faps(params, state, frame, residual, level.data(), motion.data());
  state.prev_mask = frame.mask;
  if (frame.mask[0]) state.prev_viseme = frame.viseme;
  if (frame.mask[1]) state.prev_expression = frame.expression;
  state.prev_frame_number = frame.frame_number;
  state.have_prev = true;
}

}  // namespace fapx::codec

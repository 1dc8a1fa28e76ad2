#include "codec/encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "codec/frame_syntax.h"
#include "codec/stream_format.h"
#include "codec/wire.h"
#include "core/error.h"

namespace fapx {

using codec::fap_index;

namespace {

// Patterns-only: the rate-distortion weight, in 1/256 bit per squared FAPU of error
// (spec/bitstream.md, "Encoder decisions"): one bit is worth an error of 32 FAPU on one
// FAP, the scale of the pattern model's own error (measured on the real tracks: this
// weight cut patterns-only rates by 28% for 6% more error than a weight 256 times larger).
constexpr double kPatternsOnlyLambdaQ8 = 0.25;

std::int64_t rep_candidate(double value) {
  const double limit = static_cast<double>(wire::kMaxInputLevel);
  return std::llround(std::clamp(value, -limit, limit));
}

}  // namespace

struct StreamEncoder::Impl {
  TrackInfo track;
  EncodeOptions options;
  codec::StreamHeader header;
  codec::CodingParams params;
  codec::CodingState state;
  codec::FrameSyntax syntax;
  codec::ElementTally tally;
  bool header_written = false;
  const Codebook* codebook = nullptr;

  std::vector<std::uint8_t> payload;
  std::unique_ptr<codec::RangeEncoder> rc;
  std::uint64_t packet_first_frame = 0;
  std::vector<std::uint64_t> frame_end_tell;  // per frame of the open packet, 1/256 bit
  std::vector<FrameInfo> open_info;
  std::uint64_t frames_pushed = 0;

  std::vector<FrameInfo> info;
  bool keep_info = true;
  StreamStats stats;

  std::array<std::int64_t, kFapCount> target{};  // quantised input levels
  std::array<double, kFapCount> scaled{};        // input / step
  std::array<std::int64_t, kFapCount> level{};
  std::array<std::int64_t, kFapCount> motion{};

  void start(const FapFrame& first) {
    header.fap_mask = first.mask;
    params =
        codec::make_coding_params(*codebook, header.quant_mode, header.fap_quant, header.max_error,
                                  header.patterns_only(), header.fap_mask, "codebook");
    syntax.region.assign(params.regions.size(), codec::RegionSyntax{});
    tally.region.assign(params.regions.size() + 1, 0);
    stats.region_names.clear();
    for (const auto& region : params.regions) stats.region_names.push_back(region.name);
    stats.region_names.push_back("other FAPs");
    stats.region_bits.assign(stats.region_names.size(), 0.0);
  }

  std::vector<std::uint8_t> header_bytes() {
    auto bytes = codec::write_stream_header(header);
    stats.header_bits = 8 * bytes.size();
    header_written = true;
    return bytes;
  }

  void quantise(const FapFrame& frame, long frame_number) {
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const std::size_t i = fap_index(fap);
      if (!frame.mask.test(i)) continue;
      const double x = frame.value[i];
      const double y = x / params.step[i];
      if (!std::isfinite(x) || !(std::fabs(y) < static_cast<double>(wire::kMaxInputLevel)))
        throw Error("frame " + std::to_string(frame_number) + ": FAP " + std::to_string(fap) +
                    " value " + std::to_string(x) +
                    " cannot be coded: a finite value below 2^30 quantiser steps expected");
      scaled[i] = y;
      target[i] = std::llround(y);
    }
  }

  std::uint32_t mode_cost(const codec::RegionModels& rm, std::size_t ctx, int mode,
                          bool intra) const {
    if (mode == wire::kResidualNone) return codec::bit_cost_q8(rm.mode_coded[ctx], 0);
    std::uint32_t cost = codec::bit_cost_q8(rm.mode_coded[ctx], 1);
    if (!intra) cost += codec::bit_cost_q8(rm.mode_temporal[ctx], mode == wire::kResidualTemporal);
    return cost;
  }

  // Per masked FAP of the region being chosen: what every candidate needs, gathered once
  // (the candidate loop below runs up to 21 times per region and frame).
  struct MaskedFap {
    std::size_t j;  // index into region.faps
    std::size_t i;  // FAP index
    double y;       // scaled input
    double step;
    std::int64_t target;
    const codec::IntModel* spatial_model;
    const codec::IntModel* temporal_model;
    bool has_prev;           // the FAP was masked in the previous frame
    std::int64_t held_base;  // previous level + velocity (temporal prediction less motion)
    // Lower bounds of the residual bits of this FAP and of the ones after it (whatever the
    // value, the nonzero flag is coded): a candidate is dropped as soon as it cannot win.
    std::uint64_t spatial_floor_rest;
    std::uint64_t temporal_floor_rest;
  };
  std::array<MaskedFap, kFapCount> masked{};
  std::array<std::int64_t, kFapCount> spatial{};  // per masked FAP, the candidate's residuals
  std::array<std::int64_t, kFapCount> temporal{};
  std::array<std::int64_t, kFapCount> chosen_coded{};

  // Chooses pattern, rep_level and residual mode of one region by rate (bounded error) or
  // by rate + lambda x distortion (patterns only), and fills the residuals.
  void choose_region(std::size_t k, const std::bitset<kFapCount>& mask) {
    const codec::RegionTable& region = params.regions[k];
    const codec::RegionModels& rm = state.models.region[k];
    codec::RegionSyntax& rs = syntax.region[k];
    const bool intra = !state.have_prev;
    const int prev_ctx = state.prev_pattern[k] + 1;
    const std::int64_t prev_rep = state.prev_rep[k];
    const std::int64_t predicted_rep = codec::rep_prediction(state, k);
    const std::size_t mode_ctx = static_cast<std::size_t>(state.prev_mode[k] + 1);

    std::size_t count = 0;
    double sum_y2 = 0;
    for (std::size_t j = 0; j < region.faps.size(); ++j) {
      const std::size_t i = fap_index(region.faps[j]);
      if (!mask.test(i)) continue;
      MaskedFap& mf = masked[count];
      mf.j = j;
      mf.i = i;
      mf.y = scaled[i];
      mf.step = params.step[i];
      mf.target = target[i];
      const std::size_t slot = codec::model_slot(i);
      mf.spatial_model = &state.models.residual[slot][0][state.prev_delta_ctx[i]];
      mf.temporal_model = &state.models.residual[slot][1][state.prev_delta_ctx[i]];
      mf.has_prev = !intra && state.prev_mask.test(i);
      mf.held_base = mf.has_prev ? state.prev_level[i] + codec::velocity(state, i) : 0;
      chosen_coded[count] = 0;
      ++count;
      sum_y2 += scaled[i] * scaled[i];
    }
    const bool full_mask = count == region.faps.size();
    {
      std::uint64_t spatial_rest = 0;
      std::uint64_t temporal_rest = 0;
      for (std::size_t c = count; c-- > 0;) {
        const codec::BitModel& s_nz = masked[c].spatial_model->nonzero;
        const codec::BitModel& t_nz = masked[c].temporal_model->nonzero;
        spatial_rest += std::min(codec::bit_cost_q8(s_nz, 0), codec::bit_cost_q8(s_nz, 1));
        temporal_rest += std::min(codec::bit_cost_q8(t_nz, 0), codec::bit_cost_q8(t_nz, 1));
        masked[c].spatial_floor_rest = spatial_rest;
        masked[c].temporal_floor_rest = temporal_rest;
      }
    }

    // Projection of the frame on every pattern: the best rep level and its squared error.
    struct Candidate {
      int pattern;
      double error;
      double rep;
    };
    std::array<Candidate, 3> best{};
    std::size_t kept = 0;
    const int n = static_cast<int>(region.patterns.size());
    for (int p = 0; p < n; ++p) {
      const codec::PatternTable& pattern = region.patterns[static_cast<std::size_t>(p)];
      const double* ratio = pattern.ratio.data();
      double num = 0;
      double den = 0;
      if (full_mask) {
        for (std::size_t c = 0; c < count; ++c) num += ratio[c] * masked[c].y;
        den = pattern.norm2;  // the same sum, in the same order
      } else {
        for (std::size_t c = 0; c < count; ++c) {
          const double r = ratio[masked[c].j];
          num += r * masked[c].y;
          den += r * r;
        }
      }
      Candidate cand{p, sum_y2, static_cast<double>(prev_rep)};
      if (den > 0) {
        cand.rep = num / den;
        cand.error = sum_y2 - num * num / den;
      }
      // Keep the two best by error.
      if (kept < 2) {
        best[kept++] = cand;
        if (kept == 2 && best[1].error < best[0].error) std::swap(best[0], best[1]);
      } else if (cand.error < best[1].error) {
        best[1] = cand;
        if (best[1].error < best[0].error) std::swap(best[0], best[1]);
      }
    }
    // The previous pattern too: switching costs bits.
    if (state.prev_pattern[k] >= 0 && kept > 0 && best[0].pattern != state.prev_pattern[k] &&
        (kept < 2 || best[1].pattern != state.prev_pattern[k])) {
      const int p = state.prev_pattern[k];
      best[kept++] = Candidate{p, 0, static_cast<double>(prev_rep)};
    }

    std::uint64_t best_cost = std::numeric_limits<std::uint64_t>::max();
    codec::RegionSyntax chosen;

    for (std::size_t c = 0; c < kept; ++c) {
      const int p = best[c].pattern;
      const codec::PatternTable& pattern = region.patterns[static_cast<std::size_t>(p)];
      const double* ratio = pattern.ratio.data();
      std::array<std::int64_t, 7> reps{rep_candidate(best[c].rep), predicted_rep, prev_rep, 0};
      std::size_t rep_count = intra ? 1 : 3;
      const std::size_t rep_i = fap_index(pattern.rep_fap);
      if (mask.test(rep_i)) reps[rep_count++] = target[rep_i];
      if (params.patterns_only && !intra) {
        // Between the projection and the prediction: fewer bits for a little more error.
        const double gap = best[c].rep - static_cast<double>(predicted_rep);
        for (double t : {0.25, 0.5, 0.75})
          reps[rep_count++] = rep_candidate(static_cast<double>(predicted_rep) + t * gap);
      }
      const std::uint32_t pattern_cost = codec::pattern_index_cost_q8(rm, region, prev_ctx, p);
      for (std::size_t r = 0; r < rep_count; ++r) {
        const std::int64_t rep = reps[r];
        if (r > 0 && std::find(reps.begin(), reps.begin() + static_cast<long>(r), rep) !=
                         reps.begin() + static_cast<long>(r))
          continue;
        const std::uint64_t base =
            pattern_cost + (intra ? codec::int_cost_q8(rm.rep_intra[static_cast<std::size_t>(p)], rep)
                                  : codec::int_cost_q8(rm.rep_delta, rep - predicted_rep));
        if (base >= best_cost) continue;  // the residuals can only add to it
        const std::uint64_t budget = best_cost - base;
        const double rep_d = static_cast<double>(rep);
        const double rep_motion_d = static_cast<double>(rep - prev_rep);
        bool ok = true;
        bool all_zero = true;
        double distortion = 0;
        std::uint64_t spatial_cost = 0;
        std::uint64_t temporal_cost = intra ? budget : 0;
        for (std::size_t m = 0; m < count && ok; ++m) {
          // Both residual modes already cost more than the best choice so far: stop.
          const MaskedFap& mf = masked[m];
          if (!params.patterns_only && spatial_cost >= budget && temporal_cost >= budget) {
            ok = false;
            break;
          }
          // The same with what the remaining FAPs must add; an all-zero spatial residual
          // is priced without its bits, so the spatial bound holds only once one is nonzero.
          if (!params.patterns_only && !all_zero &&
              spatial_cost + mf.spatial_floor_rest >= budget &&
              (intra || temporal_cost + mf.temporal_floor_rest >= budget)) {
            ok = false;
            break;
          }
          const double ratio_j = ratio[mf.j];
          std::int64_t prediction = 0;
          ok = codec::round_level(ratio_j * rep_d, prediction);
          if (!ok) break;
          if (params.patterns_only) {
            const double e = mf.y - static_cast<double>(prediction);
            distortion += e * e * mf.step * mf.step;
            continue;
          }
          spatial[m] = mf.target - prediction;
          all_zero = all_zero && spatial[m] == 0;
          // A mode already at the budget cannot win: its exact price no longer matters.
          if (spatial_cost < budget)
            spatial_cost += codec::int_cost_q8(*mf.spatial_model, spatial[m]);
          if (!intra) {
            std::int64_t t_pred = prediction;
            if (mf.has_prev) {
              std::int64_t pattern_motion = 0;
              ok = codec::round_level(ratio_j * rep_motion_d, pattern_motion);
              t_pred = mf.held_base + pattern_motion;
            }
            temporal[m] = mf.target - t_pred;
            if (temporal_cost < budget)
              temporal_cost += codec::int_cost_q8(*mf.temporal_model, temporal[m]);
          }
        }
        if (!ok) continue;
        auto consider = [&](std::uint64_t cost, int mode,
                            const std::array<std::int64_t, kFapCount>* coded) {
          if (cost >= best_cost) return;
          best_cost = cost;
          chosen = codec::RegionSyntax{true, p, rep, mode};
          if (coded) std::copy_n(coded->begin(), count, chosen_coded.begin());
        };
        if (params.patterns_only) {
          consider(base + static_cast<std::uint64_t>(distortion * kPatternsOnlyLambdaQ8),
                   wire::kResidualNone, nullptr);
          continue;
        }
        if (all_zero) {
          consider(base + mode_cost(rm, mode_ctx, wire::kResidualNone, intra), wire::kResidualNone,
                   nullptr);
        } else {
          consider(base + spatial_cost + mode_cost(rm, mode_ctx, wire::kResidualSpatial, intra),
                   wire::kResidualSpatial, &spatial);
        }
        if (!intra) {
          consider(base + temporal_cost + mode_cost(rm, mode_ctx, wire::kResidualTemporal, intra),
                   wire::kResidualTemporal, &temporal);
        }
      }
    }
    if (best_cost == std::numeric_limits<std::uint64_t>::max()) {
      // Every prediction overflowed (an extreme codebook): rep 0 predicts 0 everywhere.
      chosen = codec::RegionSyntax{
          true, 0, 0, params.patterns_only ? wire::kResidualNone : wire::kResidualSpatial};
      for (std::size_t m = 0; m < count; ++m) chosen_coded[m] = masked[m].target;
    }
    rs = chosen;
    for (std::size_t m = 0; m < count; ++m) syntax.coded[masked[m].i] = chosen_coded[m];
  }

  void encode_frame(const FapFrame& frame, long frame_number) {
    quantise(frame, frame_number);
    syntax.frame_number = frame_number;
    syntax.mask = frame.mask;
    syntax.viseme = frame.viseme;
    syntax.expression = frame.expression;
    for (std::size_t k = 0; k < params.regions.size(); ++k) {
      syntax.region[k].active = codec::region_active(params.regions[k], frame.mask);
      if (syntax.region[k].active) choose_region(k, frame.mask);
    }
    const bool intra = !state.have_prev;
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const std::size_t i = fap_index(fap);
      if (params.region_of[i] >= 0 || !frame.mask.test(i)) continue;
      syntax.coded[i] = !intra && state.prev_mask.test(i)
                            ? target[i] - state.prev_level[i] - codec::velocity(state, i)
                            : target[i];
    }
    codec::EncodeSide side{*rc};
    codec::code_frame(side, params, state, syntax, tally);
    if (!codec::reconstruct_levels(params, state, syntax, level, motion))
      throw Error("frame " + std::to_string(frame_number) + ": level out of range");
    if (!params.patterns_only) {
      // The bound rests on this: what the decoder will rebuild is the quantised input.
      for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
        const std::size_t i = fap_index(fap);
        if (frame.mask.test(i) && level[i] != target[i])
          throw Error("internal error: frame " + std::to_string(frame_number) + " FAP " +
                      std::to_string(fap) + " would not decode to its quantised value");
      }
    }
    codec::advance_state(params, state, syntax, level, motion);
    frame_end_tell.push_back(rc->tell_q8());
    if (keep_info) {
      FrameInfo fi;
      fi.intra = intra;
      fi.pattern_index.resize(params.regions.size(), -1);
      for (std::size_t k = 0; k < params.regions.size(); ++k)
        if (syntax.region[k].active) fi.pattern_index[k] = syntax.region[k].pattern;
      open_info.push_back(std::move(fi));
    }
  }

  void open_packet() {
    payload.clear();
    rc = std::make_unique<codec::RangeEncoder>(payload);
    state.reset(params);
    packet_first_frame = frames_pushed;
    state.packet_first_frame = static_cast<std::int64_t>(packet_first_frame);
    frame_end_tell.clear();
    open_info.clear();
  }

  void close_packet(std::vector<std::uint8_t>& out) {
    if (!rc || frame_end_tell.empty()) return;
    rc->finish();
    const std::size_t before = out.size();
    codec::write_packet(out, packet_first_frame, static_cast<std::uint32_t>(frame_end_tell.size()),
                        payload, header.intra_period);
    const auto packet_bits = static_cast<std::int64_t>(8 * (out.size() - before));
    // Whole bits per frame that telescope to the payload's final tell; the rest of the
    // packet (framing, CRC, flush) is counted on its first frame.
    std::int64_t previous = 0;
    std::int64_t coded_bits = 0;
    std::vector<std::int64_t> bits(frame_end_tell.size());
    for (std::size_t f = 0; f < frame_end_tell.size(); ++f) {
      const auto rounded = static_cast<std::int64_t>((frame_end_tell[f] + 128) / 256);
      bits[f] = rounded - previous;
      previous = rounded;
      coded_bits += bits[f];
    }
    const std::int64_t overhead = packet_bits - coded_bits;
    bits[0] += overhead;
    tally.element[static_cast<std::size_t>(SyntaxElement::kPacketOverhead)] +=
        static_cast<std::uint64_t>(std::max<std::int64_t>(overhead, 0)) * 256;
    if (keep_info) {
      for (std::size_t f = 0; f < open_info.size(); ++f) {
        open_info[f].bits = static_cast<std::uint32_t>(std::max<std::int64_t>(bits[f], 0));
        info.push_back(std::move(open_info[f]));
      }
    }
    ++stats.packets;
    rc.reset();
    frame_end_tell.clear();
    open_info.clear();
  }
};

StreamEncoder::StreamEncoder(const TrackInfo& track, const Codebook& codebook,
                             const EncodeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.track = track;
  s.options = options;
  s.codebook = &codebook;
  if (!(track.fps > 0 && track.fps <= 1e6))
    throw Error("encode: fps " + std::to_string(track.fps) + " out of range (0, 1e6]");
  codec::StreamHeader& h = s.header;
  h.version_major = wire::kVersionMajor;
  h.version_minor = wire::kVersionMinor;
  h.fps = track.fps;
  if (options.max_error) {
    if (!(*options.max_error > 0 && *options.max_error <= 1e6))
      throw Error("encode: --max-error must be a number in (0, 1e6] FAPU");
    h.quant_mode = wire::kQuantModeMaxError;
    h.max_error = *options.max_error;
    h.fap_quant = 0;
  } else {
    if (options.quant < 0 || options.quant > 31)
      throw Error("encode: --quant must be 0..31, got " + std::to_string(options.quant));
    h.quant_mode = wire::kQuantModeFapQuant;
    h.fap_quant = static_cast<std::uint8_t>(options.quant);
  }
  int period = options.intra_period;
  if (period == 0) period = std::max(1, static_cast<int>(std::lround(track.fps)));
  if (period < 1 || period > static_cast<int>(wire::kMaxFramesPerPacket))
    throw Error("encode: --intra must be 1.." + std::to_string(wire::kMaxFramesPerPacket));
  h.intra_period = static_cast<std::uint32_t>(std::min<long>(period, wire::kMaxFramesPerPacket));
  if (options.patterns_only) h.flags |= wire::kFlagPatternsOnly;
  if (options.embed_codebook) {
    h.flags |= wire::kFlagCodebookEmbedded;
    h.codebook = serialize_codebook(codebook);
  }
  h.codebook_id = codec::codebook_id_of(codebook_hash(codebook));
  h.track_version = track.version;
  h.track_name = track.name;
  // Validate the codebook now, not at the first frame.
  (void)codec::make_coding_params(codebook, h.quant_mode, h.fap_quant, h.max_error,
                                  options.patterns_only, {}, "codebook");
}

StreamEncoder::~StreamEncoder() = default;

void StreamEncoder::push(const FapFrame& frame, long frame_number, std::vector<std::uint8_t>& out) {
  Impl& s = *impl_;
  if (!s.header_written) {
    s.start(frame);
    auto bytes = s.header_bytes();
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  if (!s.rc) s.open_packet();
  s.encode_frame(frame, frame_number);
  ++s.frames_pushed;
  if (s.frame_end_tell.size() >= s.header.intra_period) s.close_packet(out);
}

void StreamEncoder::finish(std::vector<std::uint8_t>& out) {
  Impl& s = *impl_;
  if (!s.header_written) {
    s.start(FapFrame{});
    auto bytes = s.header_bytes();
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  s.close_packet(out);
  for (std::size_t e = 0; e < kSyntaxElementCount; ++e)
    s.stats.element_bits[e] = static_cast<double>(s.tally.element[e]) / 256.0;
  for (std::size_t r = 0; r < s.tally.region.size(); ++r)
    s.stats.region_bits[r] = static_cast<double>(s.tally.region[r]) / 256.0;
}

const std::vector<FrameInfo>& StreamEncoder::frame_info() const { return impl_->info; }
void StreamEncoder::set_keep_frame_info(bool keep) { impl_->keep_info = keep; }
const StreamStats& StreamEncoder::stats() const { return impl_->stats; }

}  // namespace fapx

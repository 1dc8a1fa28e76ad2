#include "codec/encoder.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <optional>

#include "codec/frame_syntax.h"
#include "codec/packet_search.h"
#include "codec/region_search.h"
#include "codec/stream_format.h"
#include "codec/visual_bound.h"
#include "codec/wire.h"
#include "core/error.h"

namespace fapx {

using codec::fap_index;

struct StreamEncoder::Impl {
  TrackInfo track;
  EncodeOptions options;
  codec::StreamHeader header;
  codec::CodingParams params;
  codec::CodingState state;
  codec::FrameSyntax syntax;
  codec::ElementTally tally;
  bool header_written = false;
  std::vector<std::uint8_t> header_copy;  // the stream header's bytes, repeated
  const Codebook* codebook = nullptr;

  std::vector<std::uint8_t> payload;
  std::optional<codec::EncodeSide> coder;  // the open packet's
  bool packet_open = false;
  std::uint64_t packet_first_frame = 0;
  // Low delay (2.1): frames per packet when below the intra period; the open packet
  // continues from the one before (no reset of models and state).
  std::uint32_t packet_frames = 0;
  bool packet_continues = false;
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
  std::unique_ptr<codec::RegionSearch> search;
  codec::SearchCheck* check = nullptr;  // tests (codec/region_search.h)
  std::array<std::int64_t, kFapCount> coded_before{};
  // Patterns-only with a visual bound (codec/visual_bound.h): the regions' residuals.
  bool visual = false;
  std::unique_ptr<codec::VisualBound> visual_bound;
  // Patterns only: the frames of the open packet, coded when it is complete.
  std::unique_ptr<codec::PacketSearch> packet_search;
  std::vector<FapFrame> pending;
  std::vector<long> pending_number;

  void start(const FapFrame& first) {
    header.fap_mask = first.mask;
    params = codec::make_coding_params(*codebook, header.quant_mode, header.fap_quant,
                                       header.max_error, header.patterns_only(), header.fap_mask,
                                       "codebook", header.region_quant);
    syntax.region.assign(params.regions.size(), codec::RegionSyntax{});
    search = std::make_unique<codec::RegionSearch>(params, options.patterns_only_lambda,
                                                   params.patterns_only || visual);
    if (visual)
      visual_bound = std::make_unique<codec::VisualBound>(
          params, *options.visual_model, options.max_visual_error, options.patterns_only_lambda);
    if ((params.patterns_only || visual) && options.packet_search_beam > 0 &&
        packet_frames == header.intra_period)
      packet_search = std::make_unique<codec::PacketSearch>(params, options.patterns_only_lambda,
                                                            options.packet_search_beam);
    if (packet_search && visual_bound) packet_search->set_visual_bound(visual_bound.get());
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
    header_copy = bytes;
    return bytes;
  }

  // The copies of the header (spec/bitstream.md 9.2): before the intra packet that starts
  // intra period n when n is a multiple of K.
  void write_header_copy(std::vector<std::uint8_t>& out) {
    if (options.header_every <= 0 || packet_continues) return;
    const std::uint64_t period_index = packet_first_frame / header.intra_period;
    if (period_index == 0 || period_index % static_cast<std::uint64_t>(options.header_every) != 0)
      return;
    out.insert(out.end(), header_copy.begin(), header_copy.end());
    stats.header_bits += 8 * header_copy.size();
  }

  void quantise(const FapFrame& frame, long frame_number) {
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const std::size_t i = fap_index(fap);
      if (!frame.mask[i]) continue;
      const double x = frame.value[i];
      const double y = x / params.step[i];
      if (!std::isfinite(x) || !(std::fabs(y) < static_cast<double>(wire::kMaxInputLevel)))
        throw Error("frame " + std::to_string(frame_number) + ": FAP " + std::to_string(fap) +
                    " value " + short_number(x) +
                    " cannot be coded: a finite value below 2^30 quantiser steps expected");
      scaled[i] = y;
      // llround(y) without the library call, |y| < 2^30: truncate, then step away from
      // zero when the exact remainder is at least a half.
      const auto whole = static_cast<std::int64_t>(y);
      const double rest = y - static_cast<double>(whole);
      target[i] =
          whole + static_cast<std::int64_t>(rest >= 0.5) - static_cast<std::int64_t>(rest <= -0.5);
    }
  }

  void choose_region(std::size_t k, const FapFrame& frame, long frame_number) {
    const codec::SearchInput in{&frame.mask, &scaled, &target};
    if (check) coded_before = syntax.coded;
    const codec::RegionDecision d = search->choose(state, k, in, syntax.coded);
    syntax.region[k] = d.syntax;
    if (check)
      check->region_decided(*search, state, k, in, coded_before, d, syntax.coded, frame_number);
  }

  // Codes one frame with rc into tally. forced: the packet search's choices for frame t
  // of the packet (patterns only), else each region is chosen here, frame by frame.
  void encode_frame(const FapFrame& frame, long frame_number, codec::ElementTally& into,
                    const codec::PacketSearch* forced, std::size_t t) {
    quantise(frame, frame_number);
    syntax.frame_number = frame_number;
    syntax.mask = frame.mask;
    syntax.viseme = frame.viseme;
    syntax.expression = frame.expression;
    search->begin_frame(state);
    for (std::size_t k = 0; k < params.regions.size(); ++k) {
      syntax.region[k].active = codec::region_active(params.regions[k], frame.mask);
      if (!syntax.region[k].active) continue;
      if (forced) {
        syntax.region[k] = forced->decision(t, k);
        // The search followed the coder's rep prediction along its path (tests).
        if (check && state.have_prev)
          check->rep_predicted(k, forced->predicted_rep(t, k), codec::rep_prediction(state, k),
                               frame_number);
        for (int fap : params.regions[k].faps) syntax.coded[fap_index(fap)] = 0;
      } else {
        choose_region(k, frame, frame_number);
      }
      if (visual_bound) {
        const codec::SearchInput in{&frame.mask, &scaled, &target};
        visual_bound->carry(state, k, in, syntax.region[k], syntax.coded);
      }
    }
    const bool intra = !state.have_prev;
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      const std::size_t i = fap_index(fap);
      if (params.region_of[i] >= 0 || !frame.mask[i]) continue;
      syntax.coded[i] = !intra && state.prev_mask[i]
                            ? target[i] - state.prev_level[i] - codec::velocity(state, i)
                            : target[i];
    }
    search->note_coded(state, syntax);
    codec::code_frame(*coder, params, state, syntax, into);
    if (!codec::reconstruct_levels(params, state, syntax, level, motion))
      throw Error("frame " + std::to_string(frame_number) + ": level out of range");
    if (!params.patterns_only && !visual) {
      // The bound rests on this: what the decoder will rebuild is the quantised input.
      for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
        const std::size_t i = fap_index(fap);
        if (frame.mask[i] && level[i] != target[i])
          throw Error("internal error: frame " + std::to_string(frame_number) + " FAP " +
                      std::to_string(fap) + " would not decode to its quantised value");
      }
    }
    codec::advance_state(params, state, syntax, level, motion);
  }

  // Codes one frame into the open packet.
  void code_into_packet(const FapFrame& frame, long frame_number, const codec::PacketSearch* forced,
                        std::size_t t) {
    encode_frame(frame, frame_number, tally, forced, t);
    frame_end_tell.push_back(coder->tell());
    if (keep_info) {
      FrameInfo fi;
      fi.intra = t == 0 && !packet_continues;
      fi.pattern_index.resize(params.regions.size(), -1);
      for (std::size_t k = 0; k < params.regions.size(); ++k)
        if (syntax.region[k].active) fi.pattern_index[k] = syntax.region[k].pattern;
      open_info.push_back(std::move(fi));
    }
  }

  // Patterns only: the packet search chooses the regions of the whole packet, then the
  // packet is coded with its choices.
  void code_pending_packet(std::vector<std::uint8_t>& out) {
    if (pending.empty()) return;
    const std::uint64_t first = frames_pushed - pending.size();
    packet_search->clear();
    for (std::size_t t = 0; t < pending.size(); ++t) {
      quantise(pending[t], pending_number[t]);
      packet_search->add_frame(pending[t].mask, scaled, target);
    }
    packet_search->solve();
    open_packet(first);
    for (std::size_t t = 0; t < pending.size(); ++t)
      code_into_packet(pending[t], pending_number[t], packet_search.get(), t);
    pending.clear();
    pending_number.clear();
    close_packet(out);
  }

  void open_packet(std::uint64_t first_frame) {
    payload.clear();
    // Low delay: a packet that does not start an intra period continues the one before.
    packet_continues = first_frame % header.intra_period != 0;
    coder.emplace(codec::EncodeSide{codec::RangeEncoder(payload)});
    packet_open = true;
    if (!packet_continues) state.reset(params);
    packet_first_frame = first_frame;
    state.packet_first_frame = static_cast<std::int64_t>(packet_first_frame);
    frame_end_tell.clear();
    open_info.clear();
  }

  void close_packet(std::vector<std::uint8_t>& out) {
    if (!packet_open || frame_end_tell.empty()) return;
    coder->rc.finish();
    write_header_copy(out);
    const std::size_t before = out.size();
    codec::write_packet(out, packet_first_frame, static_cast<std::uint32_t>(frame_end_tell.size()),
                        payload, header.intra_period, packet_continues);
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
    coder.reset();
    packet_open = false;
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
  s.check = codec::active_search_check();
  if (!(track.fps > 0 && track.fps <= 1e6))
    throw Error("encode: fps " + short_number(track.fps) + " out of range (0, 1e6]");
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
  if (options.packet_frames < 0 || options.packet_frames > period)
    throw Error("encode: --packet must be 1.." + std::to_string(period) +
                " frames (the intra period), got " + std::to_string(options.packet_frames));
  s.packet_frames = options.packet_frames == 0 ? h.intra_period
                                               : static_cast<std::uint32_t>(options.packet_frames);
  if (s.packet_frames < h.intra_period) h.version_minor = wire::kVersionMinorLowDelay;
  if (!(options.patterns_only_lambda >= 0 && options.patterns_only_lambda <= 1e3))
    throw Error("encode: --lambda must be a number in [0, 1000] (bits per FAPU of error), got " +
                std::to_string(options.patterns_only_lambda));
  if (options.header_every < 0 || options.header_every > 65535)
    throw Error("encode: --header-every must be 0..65535 intra periods, got " +
                std::to_string(options.header_every));
  if (options.packet_search_beam < 0 || options.packet_search_beam > 64)
    throw Error("encode: --packet-beam must be 0..64, got " +
                std::to_string(options.packet_search_beam));
  if (!(options.max_visual_error >= 0 && options.max_visual_error <= 1e6))
    throw Error("encode: --max-visual-error must be a number of millimetres in [0, 1e6], got " +
                short_number(options.max_visual_error));
  s.visual = options.patterns_only && options.visual_model && !options.visual_model->empty() &&
             options.max_visual_error > 0;
  // A visually bounded stream carries its residuals in the bounded syntax.
  if (options.patterns_only && !s.visual) h.flags |= wire::kFlagPatternsOnly;
  if (options.embed_codebook) {
    h.flags |= wire::kFlagCodebookEmbedded;
    h.codebook = serialize_codebook(codebook);
  }
  h.codebook_id = codec::codebook_id_of(codebook_hash(codebook));
  // A codebook outside the stream is checked by its whole hash (2.2); an embedded one is
  // hashed by the decoder on arrival. The lowest version that holds the stream's features.
  if (!options.embed_codebook) {
    h.codebook_check = codebook_hash(codebook);
    h.version_minor = std::max(h.version_minor, wire::kVersionMinorCodebookCheck);
  }
  h.track_version = track.version;
  h.track_name = track.name;
  // Validate the codebook now, not at the first frame.
  const codec::CodingParams checked = codec::make_coding_params(
      codebook, h.quant_mode, h.fap_quant, h.max_error, options.patterns_only, {}, "codebook");
  if (options.region_quant < 0 || options.region_quant > 31)
    throw Error("encode: --region-quant must be 0..31, got " +
                std::to_string(options.region_quant));
  if (options.region_quant != 0 && !(s.visual && h.quant_mode == wire::kQuantModeFapQuant))
    throw Error(
        "encode: --region-quant applies to patterns-only streams with a visual bound and --quant");
  // A visually bounded stream codes its regions at the steps the bound needs and the plain
  // FAPs at fap_quant's (2.3; spec/bitstream.md 11.1).
  if (s.visual && h.quant_mode == wire::kQuantModeFapQuant) {
    const int region_quant =
        options.region_quant != 0
            ? options.region_quant
            : codec::region_quant_for(checked, *options.visual_model, options.max_visual_error);
    if (region_quant != std::max<int>(h.fap_quant, 1)) {
      h.region_quant = static_cast<std::uint8_t>(region_quant);
      h.version_minor = std::max(h.version_minor, wire::kVersionMinorRegionQuant);
    }
  }
}

StreamEncoder::~StreamEncoder() = default;

void StreamEncoder::push(const FapFrame& frame, long frame_number, std::vector<std::uint8_t>& out) {
  Impl& s = *impl_;
  if (!s.header_written) {
    s.start(frame);
    auto bytes = s.header_bytes();
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  if (s.packet_search) {
    s.pending.push_back(frame);
    s.pending_number.push_back(frame_number);
    ++s.frames_pushed;
    if (s.pending.size() >= s.header.intra_period) s.code_pending_packet(out);
    return;
  }
  if (!s.packet_open) s.open_packet(s.frames_pushed);
  s.code_into_packet(frame, frame_number, nullptr, s.frame_end_tell.size());
  ++s.frames_pushed;
  if (s.frame_end_tell.size() >= s.packet_frames || s.frames_pushed % s.header.intra_period == 0)
    s.close_packet(out);
}

void StreamEncoder::finish(std::vector<std::uint8_t>& out) {
  Impl& s = *impl_;
  if (!s.header_written) {
    s.start(FapFrame{});
    auto bytes = s.header_bytes();
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  s.code_pending_packet(out);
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

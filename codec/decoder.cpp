#include "codec/decoder.h"

#include <algorithm>
#include <bit>
#include <cstdio>

#include "codec/frame_syntax.h"
#include "codec/stream_format.h"
#include "codec/wire.h"
#include "core/error.h"

namespace fapx {

using codec::fap_index;

namespace {

std::string hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

// The codebook_id of a stream header; the codebook's own 64-bit hash ends in these digits.
std::string hex32(std::uint32_t v) {
  char text[9];
  std::snprintf(text, sizeof text, "%08x", static_cast<unsigned>(v));
  return text;
}

// Bits in which a and b differ over their common length.
std::size_t bit_distance(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  std::size_t bits = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    bits += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(a[i] ^ b[i])));
  return bits;
}

// A stretch of bytes that differs from a good stream header in 1 to this many bits is a
// damaged copy of it (spec/bitstream.md 9.2); two different streams' headers differ in far
// more (the codebook_id alone is 32 bits of hash).
constexpr std::size_t kMaxCopyDamageBits = 16;

// Headers up to this size are corrected when one bit is wrong (spec/bitstream.md 9.2):
// 8 x 1024 trials at most. CRC-32 has a Hamming distance of 4 or more at these lengths, so
// no two-bit error is mistaken for another header with one bit wrong.
constexpr std::size_t kMaxCorrectedHeader = 1024;

std::string frame_range(std::uint64_t first, std::uint64_t last) {
  return first == last ? "frame " + std::to_string(first)
                       : "frames " + std::to_string(first) + ".." + std::to_string(last);
}

}  // namespace

struct StreamDecoder::Impl {
  std::string source;
  DecodeOptions options;
  FrameSink sink;

  std::vector<std::uint8_t> buf;
  std::size_t pos = 0;
  std::uint64_t base = 0;  // stream offset of buf[0]
  bool finishing = false;

  bool have_header = false;
  std::vector<std::uint8_t> header_raw;
  codec::StreamHeader header;
  Codebook embedded;
  codec::CodingParams params;
  codec::CodingState state;
  codec::FrameSyntax syntax;
  codec::ElementTally tally;
  codec::ElementTally packet_tally;  // one packet's, added to tally when the packet is good
  StreamDescription description;
  StreamStats stats;
  std::vector<std::string> warnings;

  std::uint64_t next_frame = 0;
  std::uint64_t frames_out = 0;
  bool any_packet = false;
  bool warned_growth = false;
  // Before the first good header: where the damaged ones began (stream offsets, the
  // last 8).
  std::vector<std::uint64_t> damaged_headers;
  std::uint64_t looked_for = ~std::uint64_t{0};    // damaged_header_length(): the header at
  std::size_t looked_to = 0;                       // this offset, looked at up to here
  std::vector<std::uint8_t> corrected_raw;         // a header corrected by correct_one_bit()
  std::uint64_t tried_offset = ~std::uint64_t{0};  // correct_one_bit(): the header tried
  std::size_t tried_bytes = 0;                     // with this many bytes
  int corrections_left = 16;
  int segments = 1;  // streams met (a second stream header starts another)
  bool have_last = false;
  // 2.1: the state after the last packet decoded is what a continuation packet at
  // next_frame carries on from; false after damage, a gap or a new header.
  bool chain = false;
  FapFrame last_frame;
  long last_number = 0;

  struct Damage {
    std::uint64_t offset;
    std::string problem;
  };
  std::optional<Damage> damage;

  // One packet's output, emitted only when the whole packet decoded.
  std::vector<FapFrame> out_frames;
  std::vector<long> out_numbers;
  std::vector<FrameInfo> out_info;
  std::size_t out_count = 0;

  std::uint64_t offset() const { return base + pos; }

  void note_damage(std::uint64_t at, std::string problem) {
    if (!damage) damage = Damage{at, std::move(problem)};
  }

  // A gap or damage is closed by the next good packet starting at first_frame.
  void resolve_damage(std::uint64_t first_frame, std::uint64_t resumed_at) {
    if (!damage) return;
    std::string text =
        source + ": byte " + std::to_string(damage->offset) + ": " + damage->problem + "; ";
    if (first_frame > next_frame) {
      text += frame_range(next_frame, first_frame - 1) + " lost";
    } else {
      text += "no frame lost";
    }
    text += ", decoding resumed at byte " + std::to_string(resumed_at) + " (frame " +
            std::to_string(first_frame) + ")";
    warnings.push_back(text);
    damage.reset();
  }

  void install_header(const codec::StreamHeader& h, std::span<const std::uint8_t> raw,
                      bool count_bits = true) {
    const Codebook* codebook = nullptr;
    const std::string needed = h.codebook_check ? hex64(*h.codebook_check) : hex32(h.codebook_id);
    if (h.codebook_embedded()) {
      embedded = parse_codebook(h.codebook, source + " (embedded codebook)");
      if (codec::codebook_id_of(codebook_hash(embedded)) != h.codebook_id)
        throw Error(source + ": byte " + std::to_string(offset()) +
                    ": embedded codebook does not match codebook_id " + hex32(h.codebook_id));
      codebook = &embedded;
    } else if (options.external) {
      if (codec::codebook_id_of(codebook_hash(*options.external)) != h.codebook_id)
        throw Error(source + ": stream needs codebook " + needed + ", the codebook given is " +
                    hex64(codebook_hash(*options.external)));
      codebook = options.external;
    } else {
      const Codebook& fallback = default_codebook();
      if (codec::codebook_id_of(codebook_hash(fallback)) != h.codebook_id)
        throw Error(source + ": stream needs codebook " + needed +
                    ", which is not the default codebook (" + hex64(codebook_hash(fallback)) +
                    "): give it with --codebook");
      codebook = &fallback;
    }
    // 2.2: the whole content hash, not just its low 32 bits (spec/bitstream.md 3).
    if (h.codebook_check && codebook_hash(*codebook) != *h.codebook_check)
      throw Error(source + ": byte " + std::to_string(offset()) + ": stream needs codebook " +
                  hex64(*h.codebook_check) + ", the codebook " +
                  (codebook == options.external ? "given" : "built in") + " is " +
                  hex64(codebook_hash(*codebook)) + " (the same codebook_id " +
                  hex32(h.codebook_id) + ", other content)");
    params = codec::make_coding_params(*codebook, h.quant_mode, h.fap_quant, h.max_error,
                                       h.patterns_only(), h.fap_mask, source + " codebook",
                                       h.region_quant);
    header = h;
    header_raw.assign(raw.begin(), raw.end());
    have_header = true;
    syntax.region.assign(params.regions.size(), codec::RegionSyntax{});
    tally.region.assign(params.regions.size() + 1, 0);
    chain = false;

    StreamDescription& d = description;
    d.version_major = h.version_major;
    d.version_minor = h.version_minor;
    d.track = TrackInfo{h.track_version, h.track_name, h.fps};
    d.fap_quant = h.fap_quant;
    d.region_quant = h.region_quant;
    d.max_error.reset();
    if (h.quant_mode == wire::kQuantModeMaxError) d.max_error = h.max_error;
    d.patterns_only = h.patterns_only();
    d.codebook_embedded = h.codebook_embedded();
    d.codebook_hash = codebook_hash(*codebook);  // the full hash of the one that matched
    d.intra_period = static_cast<int>(h.intra_period);
    d.region_names.clear();
    for (const auto& region : params.regions) d.region_names.push_back(region.name);
    stats.region_names = d.region_names;
    stats.region_names.push_back("other FAPs");
    stats.region_bits.assign(stats.region_names.size(), 0.0);
    if (count_bits) stats.header_bits += 8 * raw.size();
  }

  void note_damaged_header(std::uint64_t at_offset) {
    if (damaged_headers.size() == 8) damaged_headers.erase(damaged_headers.begin());
    damaged_headers.push_back(at_offset);
  }

  // The first good header at stream offset at_offset: is a damaged copy of it among the
  // bytes kept before it? Then returns where the packets after that copy begin.
  std::optional<std::uint64_t> recover_before(std::uint64_t at_offset,
                                              std::span<const std::uint8_t> raw) const {
    std::vector<std::uint64_t> candidates;
    if (base == 0) candidates.push_back(0);  // a file or pipe: its first bytes
    candidates.insert(candidates.end(), damaged_headers.begin(), damaged_headers.end());
    for (const std::uint64_t at : candidates) {
      if (at < base || at + raw.size() > at_offset) continue;
      const auto copy = std::span<const std::uint8_t>(buf).subspan(
          static_cast<std::size_t>(at - base), raw.size());
      const std::size_t bits = bit_distance(copy, raw);
      if (bits > 0 && bits <= kMaxCopyDamageBits) return at + raw.size();
    }
    return std::nullopt;
  }

  // Frame f's bits: the coder's tell() after it (1/256 bit) rounded, less coded_bits, the
  // whole bits of the packet's frames before it. Returns the whole bits up to frame f.
  std::int64_t note_frame_bits(std::size_t f, std::uint64_t tell_q8, std::int64_t coded_bits) {
    const auto rounded = static_cast<std::int64_t>((tell_q8 + 128) / 256);
    out_info[f].bits = static_cast<std::uint32_t>(rounded - coded_bits);
    return rounded;
  }
  // The packet's bits beyond its frames' (framing, CRC, the coder's flush) counted on its
  // first frame, so that the frames' bits sum to the stream; returns them.
  std::int64_t add_packet_overhead(const codec::PacketView& packet, std::int64_t coded_bits) {
    const std::int64_t overhead = static_cast<std::int64_t>(8 * packet.size) - coded_bits;
    out_info[0].bits = static_cast<std::uint32_t>(
        std::max<std::int64_t>(static_cast<std::int64_t>(out_info[0].bits) + overhead, 0));
    return overhead;
  }

  // Decodes a packet whose CRC is right; false on a syntax error.
  bool decode_packet(const codec::PacketView& packet) {
    return options.element_stats ? decode_packet_with<true>(packet)
                                 : decode_packet_with<false>(packet);
  }
  template <bool Tally>
  bool decode_packet_with(const codec::PacketView& packet) {
    // Reused from packet to packet: no allocation per frame.
    if (out_frames.size() < packet.frame_count) {
      out_frames.resize(packet.frame_count);
      out_numbers.resize(packet.frame_count);
      out_info.resize(packet.frame_count);
    }
    out_count = 0;
    codec::ElementTally& local = packet_tally;
    local.element.fill(0);
    local.region.assign(params.regions.size() + 1, 0);
    if (!packet.continuation) state.reset(params);
    chain = false;
    state.packet_first_frame = static_cast<std::int64_t>(packet.first_frame);
    codec::DecodeSide<Tally> coder{
        codec::RangeDecoder(packet.payload.data(), packet.payload.data() + packet.payload.size())};
    std::array<std::int64_t, kFapCount> level{};
    std::array<std::int64_t, kFapCount> motion{};
    std::int64_t coded_bits = 0;
    for (std::uint32_t f = 0; f < packet.frame_count; ++f) {
      const bool intra = !state.have_prev;
      if (!codec::code_frame(coder, params, state, syntax, local)) return false;
      if (!codec::reconstruct_levels(params, state, syntax, level, motion)) return false;
      codec::advance_state(params, state, syntax, level, motion);
      FapFrame& frame = out_frames[f];
      frame.mask = syntax.mask;
      // state.prev_present is this frame's mask now, 0 or 1 per FAP.
      codec::levels_to_fapu(level, state.prev_present, params.step, frame.value);
      frame.viseme = syntax.mask.test(0) ? syntax.viseme : Viseme{};
      frame.expression = syntax.mask.test(1) ? syntax.expression : Expression{};
      out_numbers[f] = syntax.frame_number;
      ++out_count;
      FrameInfo& info = out_info[f];
      info.concealed = false;
      info.intra = intra;
      info.pattern_index.resize(params.regions.size());  // allocates once per slot
      for (std::size_t k = 0; k < params.regions.size(); ++k)
        info.pattern_index[k] = syntax.region[k].active ? syntax.region[k].pattern : -1;
      coded_bits = note_frame_bits(f, coder.rc.tell_q8(), coded_bits);
    }
    if (coder.rc.corrupt()) return false;
    chain = true;
    const std::int64_t overhead = add_packet_overhead(packet, coded_bits);
    if constexpr (!Tally) return true;
    for (std::size_t e = 0; e < kSyntaxElementCount; ++e) tally.element[e] += local.element[e];
    tally.element[static_cast<std::size_t>(SyntaxElement::kPacketOverhead)] +=
        static_cast<std::uint64_t>(std::max<std::int64_t>(overhead, 0)) * 256;
    for (std::size_t r = 0; r < local.region.size(); ++r) tally.region[r] += local.region[r];
    return true;
  }

  // Warns once when the output outgrows the input (spec/bitstream.md, section 9).
  void check_growth(std::uint64_t at_offset) {
    constexpr std::uint64_t kFloor = 10000;
    if (warned_growth || frames_out < kFloor) return;
    const double bytes_in = static_cast<double>(base + buf.size());
    if (static_cast<double>(frames_out) <= options.max_frames_per_byte * bytes_in) return;
    warned_growth = true;
    warnings.push_back(source + ": byte " + std::to_string(at_offset) + ": " +
                       std::to_string(frames_out) + " frames decoded from " +
                       std::to_string(base + buf.size()) + " bytes, more than " +
                       short_number(options.max_frames_per_byte) +
                       " frames per byte: the stream claims far more frames than it carries");
  }

  void emit_packet(std::uint64_t first_frame, std::uint64_t at_offset) {
    if (first_frame > next_frame && options.conceal && have_last) {
      const std::uint64_t gap = first_frame - next_frame;
      const std::uint64_t filled = std::min(gap, options.max_concealed_gap);
      std::string text = source + ": byte " + std::to_string(at_offset) + ": concealed " +
                         frame_range(next_frame, next_frame + filled - 1) +
                         " with the last good frame";
      if (filled < gap) {
        text += "; the other " + std::to_string(gap - filled) + " frames of the gap were not " +
                "filled (at most " + std::to_string(options.max_concealed_gap) + " per gap)";
      }
      warnings.push_back(text);
      for (std::uint64_t f = next_frame; f < next_frame + filled; ++f) {
        FrameInfo info;
        info.concealed = true;
        info.pattern_index.assign(params.regions.size(), -1);
        ++last_number;
        sink(last_frame, last_number, f, info);
        ++frames_out;
      }
    }
    for (std::size_t f = 0; f < out_count; ++f) {
      sink(out_frames[f], out_numbers[f], first_frame + f, out_info[f]);
      ++frames_out;
    }
    last_frame = out_frames[out_count - 1];
    last_number = out_numbers[out_count - 1];
    have_last = true;
    next_frame = first_frame + out_count;
    any_packet = true;
    ++stats.packets;
    check_growth(at_offset);
  }

  bool at(std::span<const std::uint8_t> marker) const {
    const std::size_t avail = buf.size() - pos;
    const std::size_t n = std::min(avail, marker.size());
    return n > 0 && std::equal(marker.begin(), marker.begin() + static_cast<long>(n),
                               buf.begin() + static_cast<long>(pos));
  }

  // Moves pos to the next byte that could start a header (or, with a header, a packet).
  void scan_forward() {
    ++pos;
    while (pos < buf.size() && buf[pos] != wire::kStreamMagic[0] &&
           !(have_header && buf[pos] == wire::kPacketSync[0]))
      ++pos;
  }

  // spec/bitstream.md 9.2: a stream header (of at most kMaxCorrectedHeader bytes) with one
  // bit flipped, in its magic, its header_length or anywhere its CRC covers, is the one
  // single-bit change of the bytes at pos that parses with a matching header_crc.
  struct Correction {
    bool found = false;
    bool need_more = false;  // a candidate needs bytes that have not come yet
    codec::HeaderParse parsed;
    std::size_t bit = 0;  // the bit corrected, from pos
  };
  Correction correct_one_bit() {
    Correction c;
    const std::size_t n = std::min(buf.size() - pos, kMaxCorrectedHeader);
    // Bounded work: at most 16 headers tried, each again only when its bytes have doubled
    // (or at the end), so a header fed in small pieces costs about 10 tries, not one a piece.
    if (tried_offset != offset()) {
      if (corrections_left == 0) return c;
      --corrections_left;
      tried_offset = offset();
      tried_bytes = 0;
    } else if (!finishing && n < 2 * tried_bytes && n < kMaxCorrectedHeader) {
      c.need_more = true;
      return c;
    } else if (n == tried_bytes) {
      return c;  // the same bytes as last time
    }
    tried_bytes = n;
    std::vector<std::uint8_t> trial(buf.begin() + static_cast<long>(pos),
                                    buf.begin() + static_cast<long>(pos + n));
    auto accept = [&](std::size_t bit) {
      codec::HeaderParse r = codec::parse_stream_header(trial);
      if (r.status == codec::ParseStatus::kNeedMore && n < kMaxCorrectedHeader) c.need_more = true;
      if (r.status != codec::ParseStatus::kOk) return false;
      corrected_raw.assign(trial.begin(), trial.begin() + static_cast<long>(r.size));
      c.found = true;
      c.parsed = std::move(r);
      c.bit = bit;
      return true;
    };
    // The bits that place the CRC (magic, version, header_length): each change parsed.
    std::size_t start = 6;  // header_length's first byte
    while (start < n && start < 11 && (trial[start] & 0x80) != 0) ++start;
    ++start;  // the byte after header_length
    for (std::size_t bit = 0; bit < 8 * std::min(start, n); ++bit) {
      const auto mask = static_cast<std::uint8_t>(1u << (bit % 8));
      trial[bit / 8] ^= mask;
      if (accept(bit)) return c;
      trial[bit / 8] ^= mask;
    }
    // The bits after it: the CRC tells first (zlib's, fast), the parse confirms.
    std::uint64_t length = 0;
    for (std::size_t i = 6; i < std::min(start, n); ++i)
      length |= std::uint64_t{trial[i] & 0x7Fu} << (7 * (i - 6));
    const std::uint64_t total = start + length;
    if (length < 4 || start > n) return c;
    if (total > n) {
      if (n < kMaxCorrectedHeader) c.need_more = true;
      return c;
    }
    const auto size = static_cast<std::size_t>(total);
    for (std::size_t bit = 8 * start; bit < 8 * size; ++bit) {
      const auto mask = static_cast<std::uint8_t>(1u << (bit % 8));
      trial[bit / 8] ^= mask;
      std::uint32_t stored = 0;
      for (std::size_t k = 0; k < 4; ++k) stored |= std::uint32_t{trial[size - 4 + k]} << (8 * k);
      if (codec::crc32_of(std::span<const std::uint8_t>(trial).first(size - 4)) == stored &&
          accept(bit))
        return c;
      trial[bit / 8] ^= mask;
    }
    return c;
  }

  // Before the first header: corrects the header at pos (true), or says nothing.
  bool take_corrected(std::uint64_t at_offset, const std::string& problem) {
    if (have_header) return false;
    const Correction c = correct_one_bit();
    if (!c.found) {
      if (c.need_more && !finishing) throw NeedMore{};
      return false;
    }
    warnings.push_back(
        source + ": byte " + std::to_string(at_offset) + ": damaged stream header (" + problem +
        "): one bit corrected by its header_crc (byte " + std::to_string(at_offset + c.bit / 8) +
        ", bit " + std::to_string(c.bit % 8) + ")");
    take_header(c.parsed, corrected_raw, at_offset);
    return true;
  }

  void try_header() {
    const std::uint64_t at_offset = offset();
    auto parsed = codec::parse_stream_header(std::span<const std::uint8_t>(buf).subspan(pos));
    if (parsed.status == codec::ParseStatus::kNeedMore) {
      // A header_length one bit too large: corrected as soon as the header is in.
      if (!have_header) {
        const Correction c = correct_one_bit();
        if (c.found) {
          warnings.push_back(source + ": byte " + std::to_string(at_offset) +
                             ": damaged stream header (header_length): one bit corrected by "
                             "its header_crc (byte " +
                             std::to_string(at_offset + c.bit / 8) + ", bit " +
                             std::to_string(c.bit % 8) + ")");
          take_header(c.parsed, corrected_raw, at_offset);
          return;
        }
      }
      if (finishing) {
        note_damage(at_offset, "stream header truncated at the end of the stream");
      } else if (const auto problem = damaged_header_length()) {
        // A damaged header_length must not hold up the stream behind it.
        note_damage(at_offset, *problem);
      } else {
        throw NeedMore{};
      }
      if (!have_header) note_damaged_header(at_offset);
      scan_forward();
      return;
    }
    if (parsed.status == codec::ParseStatus::kDamaged) {
      if (parsed.problem.find("version") != std::string::npos && !have_header)
        throw Error(source + ": byte " + std::to_string(at_offset) + ": " + parsed.problem);
      if (take_corrected(at_offset, parsed.problem)) return;
      if (have_header || parsed.problem.find("magic") == std::string::npos)
        note_damage(at_offset, parsed.problem);
      if (!have_header) note_damaged_header(at_offset);
      scan_forward();
      return;
    }
    take_header(parsed, std::span<const std::uint8_t>(buf).subspan(pos, parsed.size), at_offset);
  }

  // A good header (raw: its bytes, corrected or as read) at at_offset.
  void take_header(const codec::HeaderParse& parsed, std::span<const std::uint8_t> raw,
                   std::uint64_t at_offset) {
    const bool identical =
        have_header && std::equal(raw.begin(), raw.end(), header_raw.begin(), header_raw.end());
    if (identical) stats.header_bits += 8 * raw.size();  // a copy (spec 9.2): ignored
    if (!have_header) {
      if (const auto replay_from = recover_before(at_offset, raw)) {
        // The stream began with a damaged copy of this header: the packets kept since then
        // are decoded with it, then this header is met again as a copy.
        const std::uint64_t damaged_at = *replay_from - raw.size();
        warnings.push_back(source + ": byte " + std::to_string(damaged_at) +
                           ": damaged stream header (" +
                           (damage ? damage->problem : std::string("magic \"FAPX\" damaged")) +
                           "); restored from its copy at byte " + std::to_string(at_offset) +
                           ", the packets between decoded with it");
        damage.reset();
        install_header(parsed.header, raw, false);
        pos = static_cast<std::size_t>(*replay_from - base);
        return;
      }
    }
    if (!identical) {
      if (have_header) {
        // A different stream follows (concatenated streams). One frame rate per decode:
        // another rate is refused (the frames would be re-timed); the same rate continues,
        // announced, with frame indices from 0 again.
        if (parsed.header.fps != header.fps) {
          throw Error(source + ": byte " + std::to_string(at_offset) +
                      ": a second stream header changes the frame rate from " +
                      short_number(header.fps) + " to " + short_number(parsed.header.fps) +
                      " fps (concatenated streams?); decode each stream on its own");
        }
        ++segments;
        warnings.push_back(source + ": byte " + std::to_string(at_offset) +
                           ": a second stream header (stream " + std::to_string(segments) +
                           " of the file, track '" + shorten(parsed.header.track_name, 40) + "', " +
                           short_number(parsed.header.fps) +
                           " fps): decoded after the previous one, frame indices from 0");
        resolve_damage(next_frame, at_offset);
        next_frame = 0;
        any_packet = false;
        have_last = false;
      } else if (at_offset > 0) {
        warnings.push_back(source + ": joined the stream at byte " + std::to_string(at_offset) +
                           " (the bytes before its stream header were skipped)");
      }
      install_header(parsed.header, raw);
    }
    pos += parsed.size;
  }

  // A header whose header_length claims more bytes than have come: damaged when a good
  // header follows within the bytes at hand (before the first header), or when its first
  // bytes are a damaged copy of the header in use. The problem, or nothing (wait).
  std::optional<std::string> damaged_header_length() {
    const auto rest = std::span<const std::uint8_t>(buf).subspan(pos);
    if (have_header) {
      if (rest.size() < header_raw.size()) return std::nullopt;
      const std::size_t bits = bit_distance(rest.first(header_raw.size()), header_raw);
      if (bits == 0 || bits > kMaxCopyDamageBits) return std::nullopt;
      return std::string("damaged copy of the stream header (header_length)");
    }
    // Looked at once per byte (the header at pos waits across many feeds), within the
    // kept bytes.
    if (looked_for != offset()) {
      looked_for = offset();
      looked_to = 1;
    }
    const std::size_t end = std::min(rest.size(), options.max_kept_bytes);
    for (std::size_t& at = looked_to; at + wire::kStreamMagic.size() <= end; ++at) {
      if (!std::equal(wire::kStreamMagic.begin(), wire::kStreamMagic.end(),
                      rest.begin() + static_cast<long>(at)))
        continue;
      const auto status = codec::parse_stream_header(rest.subspan(at)).status;
      if (status == codec::ParseStatus::kNeedMore) break;  // looked at again with more bytes
      if (status == codec::ParseStatus::kOk)
        return "header_length claims more bytes than come before the stream header at byte " +
               std::to_string(offset() + at);
    }
    return std::nullopt;
  }

  void try_packet() {
    const std::uint64_t at_offset = offset();
    auto parsed =
        codec::parse_packet(std::span<const std::uint8_t>(buf).subspan(pos), header.intra_period);
    if (parsed.status == codec::ParseStatus::kNeedMore) {
      if (!finishing) throw NeedMore{};
      note_damage(at_offset, "packet truncated at the end of the stream");
      scan_forward();
      return;
    }
    if (parsed.status == codec::ParseStatus::kDamaged) {
      note_damage(at_offset, "damaged packet (" + parsed.problem + ")");
      chain = false;
      scan_forward();
      return;
    }
    const codec::PacketView& packet = parsed.packet;
    if (any_packet && packet.first_frame < next_frame) {
      warnings.push_back(
          source + ": byte " + std::to_string(at_offset) + ": packet of " +
          frame_range(packet.first_frame, packet.first_frame + packet.frame_count - 1) +
          " out of order (expected frame " + std::to_string(next_frame) + "); skipped");
      pos += packet.size;
      return;
    }
    if (packet.continuation && !(chain && packet.first_frame == next_frame)) {
      // Its predecessor is lost (or the decoder joined after it): wait for an intra packet.
      if (any_packet)
        note_damage(at_offset, "continuation packet of " +
                                   frame_range(packet.first_frame,
                                               packet.first_frame + packet.frame_count - 1) +
                                   " without the packet before it");
      chain = false;
      pos += packet.size;
      return;
    }
    if (!decode_packet(packet)) {
      note_damage(at_offset,
                  "packet of " +
                      frame_range(packet.first_frame, packet.first_frame + packet.frame_count - 1) +
                      " does not follow the frame syntax");
      pos += packet.size;
      return;
    }
    if (!any_packet && !damage) next_frame = packet.first_frame;  // joining a stream
    // A CRC-valid packet that skips frames, with no damaged bytes before it, is a gap too.
    if (packet.first_frame > next_frame && !damage) {
      note_damage(at_offset, "packet starts at frame " + std::to_string(packet.first_frame) +
                                 ", frame " + std::to_string(next_frame) + " expected");
    }
    resolve_damage(packet.first_frame, at_offset);
    emit_packet(packet.first_frame, at_offset);
    pos += packet.size;
  }

  struct NeedMore {};

  void process() {
    try {
      while (pos < buf.size()) {
        if (at(wire::kStreamMagic)) {
          try_header();
        } else if (have_header && (at(wire::kPacketSync) || at(wire::kPacketContinueSync))) {
          try_packet();
        } else {
          // The stream's first bytes, one bit away from the magic: a damaged header.
          if (!have_header && offset() == 0) {
            if (buf.size() < wire::kStreamMagic.size() && !finishing) throw NeedMore{};
            const auto first = std::span<const std::uint8_t>(buf).first(
                std::min(buf.size(), wire::kStreamMagic.size()));
            if (bit_distance(first, wire::kStreamMagic) == 1 &&
                take_corrected(0, "magic \"FAPX\" damaged"))
              continue;
          }
          // With a header: damage (resynchronise). Before the first header: joining a
          // stream mid-way, reported once its header is found.
          if (have_header) note_damage(offset(), "packet_sync expected");
          scan_forward();
        }
      }
    } catch (const NeedMore&) {
    }
    // Keep the buffer small on long streams; before the first header, keep the last
    // max_kept_bytes (a damaged header's packets, spec/bitstream.md 9.2).
    const std::size_t keep = have_header ? 0 : std::min(pos, options.max_kept_bytes);
    const std::size_t cut = pos - keep;
    const std::size_t slack = have_header ? (1u << 16) : keep;  // amortised: O(1) a byte
    if (cut > slack && cut > buf.size() / 2) {
      buf.erase(buf.begin(), buf.begin() + static_cast<long>(cut));
      base += cut;
      pos -= cut;
    }
  }
};

StreamDecoder::StreamDecoder(std::string source_name, const DecodeOptions& options, FrameSink sink)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source_name);
  impl_->options = options;
  impl_->sink = std::move(sink);
}

StreamDecoder::~StreamDecoder() = default;

void StreamDecoder::feed(std::span<const std::uint8_t> bytes) {
  impl_->buf.insert(impl_->buf.end(), bytes.begin(), bytes.end());
  impl_->process();
}

void StreamDecoder::finish() {
  Impl& s = *impl_;
  s.finishing = true;
  s.process();
  if (!s.have_header) {
    const std::uint64_t length = s.base + s.buf.size();
    // A header that was found but could not be read says more than "none found".
    if (s.damage)
      throw Error(s.source + ": byte " + std::to_string(s.damage->offset) + ": " +
                  s.damage->problem + " (no valid .fapx stream header in the stream's " +
                  std::to_string(length) + " bytes)");
    throw Error(s.source +
                ": no valid .fapx stream header found (stream_header magic \"FAPX\" "
                "expected at byte 0)");
  }
  if (s.damage) {
    s.warnings.push_back(s.source + ": byte " + std::to_string(s.damage->offset) + ": " +
                         s.damage->problem + "; frames from " + std::to_string(s.next_frame) +
                         " to the end of the stream lost");
    s.damage.reset();
  }
  for (std::size_t e = 0; e < kSyntaxElementCount; ++e)
    s.stats.element_bits[e] = static_cast<double>(s.tally.element[e]) / 256.0;
  for (std::size_t r = 0; r < s.tally.region.size(); ++r)
    s.stats.region_bits[r] = static_cast<double>(s.tally.region[r]) / 256.0;
}

bool StreamDecoder::has_header() const { return impl_->have_header; }
const StreamDescription& StreamDecoder::description() const { return impl_->description; }
const std::vector<std::string>& StreamDecoder::warnings() const { return impl_->warnings; }
const StreamStats& StreamDecoder::stats() const { return impl_->stats; }
std::uint64_t StreamDecoder::frames_out() const { return impl_->frames_out; }

}  // namespace fapx

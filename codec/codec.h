// The public face of the .fapx codec (spec/bitstream.md). Owner: codec/.
// Other modules (compare, the player) use only what is declared here and in
// codec/encoder.h, codec/decoder.h (the streaming forms).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/frame.h"
#include "core/visual_model.h"
#include "patterns/codebook.h"

namespace fapx {

// Measured on the 7 Xface tracks (codec_rates, docs/codec-measurements.md "Encoder decisions").
inline constexpr double kDefaultPatternsOnlyLambda = 1.0 / 40;
inline constexpr int kDefaultPacketSearchBeam = 8;
// A copy of the stream header before the intra packet of every K-th intra period
// (spec/bitstream.md 9.2): 30 s at the default intra period, about 0.5 bits/frame.
inline constexpr int kDefaultHeaderEvery = 30;
// Patterns-only with a visual model: the default visual bound, mm (docs/codec-measurements.md,
// "The visual bound").
inline constexpr double kDefaultMaxVisualError = 1.0;

struct EncodeOptions {
  int quant = 1;                    // 0 (lossless for integers) .. 31: bound QP[fap] x quant / 2
  std::optional<double> max_error;  // one bound in FAPU for all FAPs, overrides quant
  bool patterns_only = false;       // drop the residual layer
  int intra_period = 0;             // frames between intra packets; 0 = one second
  // Low delay (bitstream 2.1): frames per packet, 1..intra_period; the packets between two
  // intra packets continue from the one before (models and prediction carried), so a
  // frame leaves the encoder after packet_frames frames, not after intra_period. 0 (or
  // intra_period): every packet intra, a 2.0 stream. Patterns-only low-delay streams are
  // chosen frame by frame (the packet search starts every packet afresh).
  int packet_frames = 0;
  // Patterns-only: what one FAPU of absolute error is worth, in bits (the encoder minimises
  // bits + lambda x the sum of |error| over the FAPs of the regions); smaller gives fewer
  // bits, more error.
  double patterns_only_lambda = kDefaultPatternsOnlyLambda;
  // Patterns-only: paths kept per region by the search over each packet's frames (0: frame
  // by frame, as in bounded streams).
  int packet_search_beam = kDefaultPacketSearchBeam;
  // Patterns-only: what an error in FAPU does to a face (core/visual_model.h, plain data).
  // With it, every region of every frame is either pattern + rep_level within
  // max_visual_error millimetres at its worst vertex, or gets the residual that brings it
  // within (codec/visual_bound.h); the stream then has the bounded syntax (residual modes),
  // its levels at the steps of `quant`. Without it (or max_visual_error 0), no visual bound.
  std::shared_ptr<const VisualModel> visual_model;
  double max_visual_error = kDefaultMaxVisualError;
  // With the visual bound: the quantiser of the FAPs of codebook regions (bitstream 2.3
  // region_quant), 1..31; the plain FAPs (head rotation, ...) keep `quant`. 0: chosen from
  // the bound and the face (codec/visual_bound.h region_quant_for).
  int region_quant = 0;
  bool embed_codebook = false;
  // K: a copy of the stream header before the intra packet of intra periods K, 2K, 3K ...
  // (spec/bitstream.md 9.2); 0: the header only at the start.
  int header_every = kDefaultHeaderEvery;
};

// What the stream header keeps of the .fap header.
struct TrackInfo {
  std::string version = "2.1";
  std::string name;
  double fps = 25.0;
};

// The syntax elements whose bits `fapx stats` reports (spec/bitstream.md names).
enum class SyntaxElement : std::uint8_t {
  kPacketOverhead,  // packet_sync, lengths, packet_crc, range coder flush
  kFrameHeader,     // frame number and mask
  kHighLevel,       // FAPs 1 (viseme) and 2 (expression)
  kPatternIndex,
  kRepValue,
  kResidualMode,
  kResidual,
  kPlainFap,  // FAPs of no pattern region
  kCount
};
inline constexpr std::size_t kSyntaxElementCount = static_cast<std::size_t>(SyntaxElement::kCount);
std::string_view syntax_element_name(SyntaxElement element);

// Per decoded frame, what the player's overlay and `fapx stats` show.
struct FrameInfo {
  std::uint32_t bits = 0;          // bits this frame cost in the stream (packet overhead and
                                   // flush counted on the packet's frames; sums to the stream)
  std::vector<int> pattern_index;  // per codebook region; -1 when not coded
  bool intra = false;              // first frame of its packet
  bool concealed = false;          // a copy of the last good frame (decode with conceal)
};

// Bits of a whole stream by syntax element and by region.
struct StreamStats {
  std::uint64_t header_bits = 0;  // stream_header(), codebook included when embedded
  std::array<double, kSyntaxElementCount> element_bits{};
  std::vector<std::string> region_names;  // codebook regions, then "other FAPs"
  std::vector<double> region_bits;
  std::uint64_t packets = 0;
};

struct DecodedStream {
  Track track;
  std::vector<FrameInfo> info;        // one per frame of track
  std::vector<std::string> warnings;  // damaged packets skipped, with byte offsets
  StreamStats stats;
};

// Whole-track convenience forms; streaming classes live in codec/encoder.h, codec/decoder.h.
std::vector<std::uint8_t> encode_track(const Track& track, const Codebook& codebook,
                                       const EncodeOptions& options);
// external: the codebook to use when the stream names one that is not embedded
// (nullptr: the default codebook). conceal: hold the last good frame across lost frames.
DecodedStream decode_stream(std::span<const std::uint8_t> bytes, const std::string& source_name,
                            const Codebook* external = nullptr, bool conceal = false);

}  // namespace fapx

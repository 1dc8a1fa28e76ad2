// The streaming .fapx decoder: bytes in as they arrive (a file, a pipe, a socket), frames
// out as soon as their packet is complete. It can join a stream at any packet (it skips to
// the next stream header, then decodes from the next packet), and it survives damage: a
// packet that fails its CRC or its syntax is reported with its byte offset and the frames
// it held, skipped, and decoding resumes at the next packet (every packet is intra).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "core/frame.h"
#include "patterns/codebook.h"

namespace fapx {

struct DecodeOptions {
  const Codebook* external = nullptr;  // used when the stream names a codebook it does not embed
  bool conceal = false;                // hold the last good frame over lost frames
  // Bits per syntax element and per region in stats() (element_bits, region_bits). Off,
  // those stay 0 and decoding is faster (no tell() after every element: about 7% of the
  // instructions of a frame); everything else in stats() and FrameInfo is the same.
  bool element_stats = true;
  // Bounds on what a stream's claims can make the decoder do (spec/bitstream.md, section 9):
  // a gap is filled with at most this many held frames (the rest stay lost, and the
  // warning says how many were filled) ...
  std::uint64_t max_concealed_gap = 65535;
  // ... and a warning, once, when the frames put out exceed this many per byte read
  // (counted from the 10,000th frame on). The encoder's densest streams, tracks that do
  // not move, stay under 20 frames per byte; packets that claim 65535 frames each with an
  // empty payload give over 3,000.
  double max_frames_per_byte = 256;
  // Before the first good stream header, the bytes read are kept (at most this many; older
  // ones are dropped). When that header turns out to be a copy of a damaged one met
  // earlier (spec/bitstream.md 9.2), the packets kept after the damaged one are decoded
  // with it.
  std::size_t max_kept_bytes = std::size_t{1} << 20;
};

// What the stream header says, for callers (stats, the player).
struct StreamDescription {
  int version_major = 0;
  int version_minor = 0;
  TrackInfo track;
  int fap_quant = 0;
  int region_quant = 0;  // 2.3: the quantiser of region FAPs when not fap_quant (else 0)
  std::optional<double> max_error;
  bool patterns_only = false;
  bool codebook_embedded = false;
  std::uint64_t codebook_hash = 0;
  int intra_period = 0;
  std::vector<std::string> region_names;
};

class StreamDecoder {
 public:
  // Called once per output frame, in order. frame_index counts frames of the stream.
  using FrameSink = std::function<void(const FapFrame& frame, long frame_number,
                                       std::uint64_t frame_index, const FrameInfo& info)>;

  StreamDecoder(std::string source_name, const DecodeOptions& options, FrameSink sink);
  ~StreamDecoder();
  StreamDecoder(const StreamDecoder&) = delete;
  StreamDecoder& operator=(const StreamDecoder&) = delete;

  // Decodes every packet that is complete in what has been fed so far. Throws fapx::Error
  // when the stream cannot be decoded at all (unsupported version, missing codebook).
  void feed(std::span<const std::uint8_t> bytes);
  // End of input: a partial packet is reported; throws fapx::Error when no stream header
  // was found.
  void finish();

  bool has_header() const;
  const StreamDescription& description() const;  // valid once has_header()
  const std::vector<std::string>& warnings() const;
  const StreamStats& stats() const;
  std::uint64_t frames_out() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fapx

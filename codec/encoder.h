// The streaming .fapx encoder: one frame in at a time, no look-ahead beyond the open packet;
// each packet's bytes come out as soon as its last frame has been pushed (spec/bitstream.md,
// "Streaming"). Bounded streams code every frame as it is pushed; patterns-only streams
// (with the packet search, EncodeOptions::packet_search_beam) code a packet's frames when
// its last one is in, so a frame's bad value is reported then.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/int_coder.h"
#include "codec/range_coder.h"
#include "core/frame.h"
#include "patterns/codebook.h"

namespace fapx::codec {

struct CodingParams;
struct CodingState;
struct FrameSyntax;
struct ElementTally;

// The encoder's own range coder: RangeEncoder's arithmetic (codec/range_coder.h), so the
// same bytes and the same tell_q8() after the same symbols, written for encoding alone: the
// coded bit selects the new interval, it is not branched on (a mispredicted branch per
// uncertain bin). Held to RangeEncoder and encode_int by tests/codec/search_test.cpp.
class FrameEncoder {
 public:
  explicit FrameEncoder(std::vector<std::uint8_t>& out) : bytes_(out) {}
  [[gnu::always_inline]] void encode(BitModel& model, int bit) {
    Interval s{low_, range_};
    code_bin(s, model, 0u - static_cast<std::uint32_t>(bit != 0));
    low_ = s.low;
    range_ = s.range;
  }
  [[gnu::always_inline]] void encode_bypass(int bit) {
    Interval s{low_, range_};
    code_bypass(s, 0u - static_cast<std::uint32_t>(bit != 0));
    low_ = s.low;
    range_ = s.range;
  }
  // encode_int(rc, model, value) of int_coder.h.
  void encode_int(IntModel& model, std::int64_t value);
  std::uint64_t tell_q8() const { return (8 * shifts_ + 32) * 256 - log2_q8(range_); }
  // RangeEncoder::finish(): the shortest ending that decodes to the same symbols.
  void finish() { bytes_.finish(low_, range_); }

 private:
  // The coder's interval, as locals of the caller: passed by value where bytes may be
  // written (renormalize), it stays in registers between the bins of an integer.
  struct Interval {
    std::uint64_t low;
    std::uint32_t range;
  };
  // A bin with its bit as a mask (all ones: 1).
  [[gnu::always_inline]] void code_bin(Interval& s, BitModel& model, std::uint32_t one) {
    const std::uint32_t bound = (s.range >> wire::kProbBits) * model.p0;
    s.low += bound & one;
    s.range = bound + ((s.range - bound - bound) & one);  // range - bound for a 1 (mod 2^32)
    model.update_masked(one);
    if (s.range < wire::kTopValue) [[unlikely]]
      s = renormalize(s);
  }
  [[gnu::always_inline]] void code_bypass(Interval& s, std::uint32_t one) {
    s.range >>= 1;
    s.low += s.range & one;
    if (s.range < wire::kTopValue) [[unlikely]]
      s = renormalize(s);
  }
  [[gnu::noinline]] Interval renormalize(Interval s) {
    low_ = s.low;
    range_ = s.range;
    normalize();
    return Interval{low_, range_};
  }
  void normalize() {
    while (range_ < wire::kTopValue) {
      range_ <<= 8;
      ++shifts_;
      bytes_.shift_low(low_);
    }
  }

  CarryWriter bytes_;  // RangeEncoder's byte side
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint64_t shifts_ = 0;
};

// frame() written by a FrameEncoder: what code_frame(EncodeSide{rc}, params, state, frame,
// tally) does (the bytes, the models and state it changes, the tally), for the encoder
// alone; frame is only read.
void write_frame(FrameEncoder& coder, const CodingParams& params, CodingState& state,
                 const FrameSyntax& frame, ElementTally& tally);

}  // namespace fapx::codec

namespace fapx {

// What the stream header keeps of the .fap header.
struct TrackInfo {
  std::string version = "2.1";
  std::string name;
  double fps = 25.0;
};

class StreamEncoder {
 public:
  // Throws fapx::Error on bad options (quant out of 0..31, max_error not > 0, fps not > 0)
  // or a codebook the codec cannot use.
  StreamEncoder(const TrackInfo& track, const Codebook& codebook, const EncodeOptions& options);
  ~StreamEncoder();
  StreamEncoder(const StreamEncoder&) = delete;
  StreamEncoder& operator=(const StreamEncoder&) = delete;

  // Codes one frame; appends to out the bytes that became ready (the stream header before
  // the first frame, a whole packet after the last frame of each packet). Throws
  // fapx::Error when a value cannot be coded (not finite, or too large for the step): at
  // its own frame, or with the packet search at the packet's last frame (or finish()).
  void push(const FapFrame& frame, long frame_number, std::vector<std::uint8_t>& out);
  // Closes the last packet (and writes the header of an empty stream).
  void finish(std::vector<std::uint8_t>& out);

  // One entry per frame of every closed packet.
  const std::vector<FrameInfo>& frame_info() const;
  // Keep frame_info() (default true); benchmarks of long streams turn it off.
  void set_keep_frame_info(bool keep);
  // Tests: price every region's candidates in full as well and throw fapx::Error when the
  // pruned search decided otherwise (many times slower).
  void set_check_search(bool check);
  // Tests and benchmarks: let the searches use their AVX-512 kernels where the processor
  // has them (default true), or price FAP by FAP (RegionSearch::set_vector_pricing) and
  // candidate by candidate (PacketSearch::set_lanes). Same streams.
  void set_vector_pricing(bool on);
  // Tests: code the frames with code_frame<EncodeSide> over RangeEncoder (the shared
  // syntax) instead of write_frame over FrameEncoder (default false). Same bytes.
  void set_reference_syntax(bool on);
  const StreamStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fapx

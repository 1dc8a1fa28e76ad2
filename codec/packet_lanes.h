// The frame syntax of up to 16 packets at once, one packet per 32-bit vector lane
// (AVX-512): the range decoder of spec/bitstream.md 5 run in lanes over the same 2.0
// bitstream, for decoding whole files fast (spec 5.5). Packets are independent (every
// packet restarts its models), so 16 of them can be decoded side by side; each lane runs
// the same syntax with its own coder state and models, and where the lanes' paths differ
// (an integer's class, a residual mode) the lanes that do not take a step are masked out.
//
// Only the syntax is decoded here (what decode_frame() gives: pattern, rep_level, mode,
// residuals, ...); the levels are then rebuilt per packet by reconstruct_levels() and
// advance_state(), as in the one-packet decoder, which is why the results are the same
// to the bit. A lane whose packet leaves the common path (a mask other than the stream
// header's, a frame-number jump, an integer of class 15 or more, a payload that ends
// damaged) is given up and reported not ok: the caller decodes that packet one by one,
// which also gives the exact error of a damaged packet.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "codec/frame_syntax.h"

namespace fapx::codec {

struct LanePacket {
  std::span<const std::uint8_t> payload;
  std::int64_t first_frame = 0;
};

struct LaneResult {
  bool ok = false;
  std::vector<FrameSyntax> frames;     // frame_count entries (only when ok)
  std::vector<std::uint64_t> tell_q8;  // RangeDecoder::tell_q8() after each frame
};

class PacketLanes {
 public:
  static constexpr std::size_t kLanes = 16;

  // True when this processor runs the lanes (AVX-512 F, BW, DQ, VL).
  static bool supported();

  explicit PacketLanes(const CodingParams& params);

  // False when these coding parameters fall outside what the lanes handle (then every
  // packet must be decoded one by one).
  bool usable() const { return usable_; }

  // Decodes the syntax of packets.size() <= kLanes packets of frame_count frames each into
  // out[0 .. packets.size()), reusing out's storage. Precondition: supported() and usable().
  void decode(std::span<const LanePacket> packets, std::uint32_t frame_count,
              std::vector<LaneResult>& out);

  // Every model of a packet's Models as one flat index (in BitModel units): the lanes keep
  // their models as [index][lane].
  struct Layout {
    std::uint32_t frame_number_next = 0, frame_number_intra = 0, mask_as_header = 0, mask_same = 0,
                  viseme_same = 0, expression_same = 0, viseme_field = 0, expression_field = 0,
                  residual = 0, plain_intra = 0, plain_delta = 0;
    std::vector<std::uint32_t> pattern_tree, rep_intra, rep_delta, mode_coded, mode_temporal;
    std::uint32_t count = 0;  // the models each lane keeps: [0, count)
  };
  // What the lanes decode of a region, worked out once from the coding parameters.
  struct RegionPlan {
    int patterns = 0;
    int tree_bits = 0;
    bool active = false;             // the region has a FAP of the header mask
    std::vector<std::uint8_t> faps;  // fap_index() of its FAPs in the header mask, in order
  };

 private:
  const CodingParams* params_;
  bool usable_ = false;
  Layout layout_;
  std::vector<std::uint32_t> initial_;  // the initial model words: p0 | count << 16
  struct alignas(64) ModelRow {
    std::uint32_t lane[kLanes];
  };
  std::vector<ModelRow> models_;     // [index][lane]: one cache line per model
  std::vector<std::uint8_t> bytes_;  // the lanes' payloads, one after another, padded
  std::vector<RegionPlan> plan_;
  std::vector<std::uint8_t> plain_;        // fap_index() of the plain FAPs in the header mask
  std::vector<std::uint32_t> plain_slot_;  // their position in params.plain
};

}  // namespace fapx::codec

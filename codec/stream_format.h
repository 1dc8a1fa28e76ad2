// The byte-aligned layers of a .fapx stream (spec/bitstream.md): stream_header() and the
// packet() framing around a range-coded payload. Little-endian, CRC-32 of zlib.
#pragma once

#include <bitset>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/fap_table.h"

namespace fapx::codec {

inline constexpr std::size_t kMaxTrackVersionLength = 255;
inline constexpr std::size_t kMaxTrackNameLength = 65535;

struct StreamHeader {
  std::uint8_t version_major = 0;
  std::uint8_t version_minor = 0;
  double fps = 25.0;
  std::uint8_t quant_mode = 0;
  std::uint8_t fap_quant = 1;
  double max_error = 0.0;
  std::uint8_t flags = 0;
  std::uint32_t intra_period = 25;
  std::uint32_t codebook_id = 0;  // codebook_id_of() the codebook the stream needs
  // 2.2, codebook not embedded: the codebook's whole content hash (codebook_check).
  std::optional<std::uint64_t> codebook_check;
  // 2.3 (written when version_minor >= 3): 0, or 1..31 with quant_mode 0: the steps of the
  // FAPs of codebook regions are QP x region_quant, the other FAPs' QP x fap_quant.
  std::uint8_t region_quant = 0;
  std::bitset<kFapCount> fap_mask;  // the mask of the first frame
  std::string track_version;        // the .fap header's version token
  std::string track_name;
  std::vector<std::uint8_t> codebook;  // serialized codebook when embedded

  bool patterns_only() const;
  bool codebook_embedded() const;
  bool operator==(const StreamHeader&) const = default;
};

// What a stream keeps of a codebook's 64-bit content hash: its low 32 bits (a wrong
// codebook passes with probability 2^-32).
std::uint32_t codebook_id_of(std::uint64_t codebook_hash);

std::vector<std::uint8_t> write_stream_header(const StreamHeader& header);

enum class ParseStatus { kOk, kNeedMore, kDamaged };

struct HeaderParse {
  ParseStatus status = ParseStatus::kNeedMore;
  StreamHeader header;
  std::size_t size = 0;  // bytes of the header when kOk
  std::string problem;   // when kDamaged: what was expected
};
// bytes starts at the magic.
HeaderParse parse_stream_header(std::span<const std::uint8_t> bytes);

struct PacketView {
  std::uint64_t first_frame = 0;
  std::uint32_t frame_count = 0;
  std::span<const std::uint8_t> payload;
  std::size_t size = 0;       // of the whole packet
  bool continuation = false;  // 2.1: packet_continue_sync (spec 4.1)
};
struct PacketParse {
  ParseStatus status = ParseStatus::kNeedMore;
  PacketView packet;
  std::string problem;
};
// bytes starts at the packet_sync (or packet_continue_sync); intra_period is the stream header's
// (packet_position counts in packets of that many frames).
PacketParse parse_packet(std::span<const std::uint8_t> bytes, std::uint32_t intra_period);

// intra_period 0 (or a packet not aligned on it) writes first_frame and frame_count
// explicitly; a packet of intra_period frames starting at a multiple of it costs less.
// continuation: a 2.1 continuation packet (packet_continue_sync).
void write_packet(std::vector<std::uint8_t>& out, std::uint64_t first_frame,
                  std::uint32_t frame_count, std::span<const std::uint8_t> payload,
                  std::uint32_t intra_period = 0, bool continuation = false);

std::uint32_t crc32_of(std::span<const std::uint8_t> bytes);

}  // namespace fapx::codec

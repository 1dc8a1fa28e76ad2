#include "codec/stream_format.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string_view>

#include "codec/int_coder.h"
#include "codec/range_coder.h"
#include "codec/wire.h"

namespace fapx::codec {

bool StreamHeader::patterns_only() const { return (flags & wire::kFlagPatternsOnly) != 0; }
bool StreamHeader::codebook_embedded() const { return (flags & wire::kFlagCodebookEmbedded) != 0; }

std::uint32_t crc32_of(std::span<const std::uint8_t> bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large spans in pieces.
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    const std::size_t piece = std::min<std::size_t>(bytes.size() - offset, 1u << 30);
    crc = crc32(crc, bytes.data() + offset, static_cast<uInt>(piece));
    offset += piece;
  }
  return static_cast<std::uint32_t>(crc);
}

namespace {

// Bits of the coding byte that v1 kept in a flags byte.
constexpr std::uint8_t kCodingPatternsOnly = 1u << 5;
constexpr std::uint8_t kCodingCodebookEmbedded = 1u << 6;

void put_u8(std::vector<std::uint8_t>& out, std::uint8_t v) { out.push_back(v); }
void put_le(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_f64(std::vector<std::uint8_t>& out, double v) {
  put_le(out, std::bit_cast<std::uint64_t>(v), 8);
}
void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

// A bounds-checked little-endian reader over a span.
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool ok() const { return ok_; }
  std::size_t position() const { return pos_; }
  std::uint64_t le(int n) {
    if (!need(static_cast<std::size_t>(n))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i)
      v |= std::uint64_t{bytes_[pos_ + static_cast<std::size_t>(i)]} << (8 * i);
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  double f64() { return std::bit_cast<double>(le(8)); }
  // LEB128, at most 5 bytes (32 bits), canonical.
  std::uint64_t varint(bool& malformed) {
    std::uint64_t v = 0;
    for (int i = 0; i < 5; ++i) {
      if (!need(1)) return 0;
      const std::uint8_t byte = bytes_[pos_++];
      v |= std::uint64_t{byte & 0x7Fu} << (7 * i);
      if (!(byte & 0x80)) {
        if (i > 0 && byte == 0) malformed = true;  // not the shortest form
        return v;
      }
    }
    malformed = true;
    return 0;
  }
  std::span<const std::uint8_t> take(std::size_t n) {
    if (!need(n)) return {};
    auto s = bytes_.subspan(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  bool need(std::size_t n) {
    if (!ok_ || bytes_.size() - pos_ < n) {
      ok_ = false;
      return false;
    }
    return true;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// The descriptor of stream_header(): the fields that binary models code in far fewer
// bytes than plain bytes would (spec/bitstream.md, "descriptor()"): the FAP mask (runs of
// present and absent FAPs), the .fap version token and the track name.
constexpr std::string_view kDefaultTrackVersion = "2.1";

// Prior weight of each byte value in a track name or version token: names are file names
// and paths, mostly lower-case letters, then digits, upper case and separators. Zero for
// control characters (model_from_counts still keeps them codable).
std::uint64_t text_prior_weight(int byte) {
  if (byte >= 'a' && byte <= 'z') return 8;
  if ((byte >= 'A' && byte <= 'Z') || (byte >= '0' && byte <= '9')) return 4;
  if (byte == '_' || byte == '.' || byte == '-' || byte == ' ' || byte == '/' || byte == '\\' ||
      byte == ':')
    return 6;
  if (byte > 32 && byte < 127) return 1;
  return 0;
}

struct DescriptorModels {
  std::array<codec::BitModel, 2> mask;  // [the previous FAP's bit]
  codec::BitModel version_is_default;
  codec::IntModel version_length;
  codec::IntModel name_length;
  std::array<codec::BitModel, 256> text;  // binary tree over the byte, node 1..255

  DescriptorModels() {
    for (int depth = 0; depth < 8; ++depth) {
      for (int prefix = 0; prefix < (1 << depth); ++prefix) {
        std::uint64_t zeros = 0;
        std::uint64_t ones = 0;
        const int below = 7 - depth;
        for (int low = 0; low < (1 << (below + 1)); ++low) {
          const int byte = (prefix << (below + 1)) | low;
          (((low >> below) & 1) ? ones : zeros) += text_prior_weight(byte);
        }
        text[static_cast<std::size_t>((1 << depth) | prefix)] =
            codec::model_from_counts(zeros, ones);
      }
    }
  }
};

template <class Side>
void code_text_byte(Side& side, DescriptorModels& m, int& byte) {
  int node = 1;
  for (int depth = 0; depth < 8; ++depth) {
    int bit = (byte >> (7 - depth)) & 1;
    side.bit(m.text[static_cast<std::size_t>(node)], bit);
    node = (node << 1) | bit;
  }
  byte = node & 0xFF;
}

struct DescriptorWriter {
  codec::RangeEncoder& rc;
  void bit(codec::BitModel& model, int& bit) { rc.encode(model, bit); }
  void integer(codec::IntModel& model, std::int64_t& value) { codec::encode_int(rc, model, value); }
};
struct DescriptorReader {
  codec::RangeDecoder& rc;
  void bit(codec::BitModel& model, int& bit) { bit = rc.decode(model); }
  void integer(codec::IntModel& model, std::int64_t& value) {
    value = codec::decode_int(rc, model);
  }
};

// descriptor(): one syntax for both directions. False when a length is out of range.
template <class Side>
bool code_descriptor(Side& side, std::bitset<kFapCount>& mask, std::string& version,
                     std::string& name) {
  DescriptorModels m;
  int previous = 0;
  for (std::size_t i = 0; i < kFapCount; ++i) {
    int present = mask.test(i);
    side.bit(m.mask[static_cast<std::size_t>(previous)], present);
    mask.set(i, present != 0);
    previous = present;
  }
  auto code_text = [&](codec::IntModel& length_model, std::string& text, std::int64_t limit) {
    std::int64_t length = static_cast<std::int64_t>(text.size());
    side.integer(length_model, length);
    if (length < 0 || length > limit) return false;
    text.resize(static_cast<std::size_t>(length));
    for (char& c : text) {
      int byte = static_cast<unsigned char>(c);
      code_text_byte(side, m, byte);
      c = static_cast<char>(byte);
    }
    return true;
  };
  int is_default = version == kDefaultTrackVersion;
  side.bit(m.version_is_default, is_default);
  if (is_default) {
    version = kDefaultTrackVersion;
  } else if (!code_text(m.version_length, version, codec::kMaxTrackVersionLength)) {
    return false;
  }
  return code_text(m.name_length, name, codec::kMaxTrackNameLength);
}

}  // namespace

std::uint32_t codebook_id_of(std::uint64_t codebook_hash) {
  return static_cast<std::uint32_t>(codebook_hash);
}

std::vector<std::uint8_t> write_stream_header(const StreamHeader& h) {
  std::vector<std::uint8_t> body;  // the fields after header_length
  std::uint8_t coding = static_cast<std::uint8_t>((h.quant_mode << 7) | (h.fap_quant & 0x1F));
  if (h.patterns_only()) coding |= kCodingPatternsOnly;
  if (h.codebook_embedded()) coding |= kCodingCodebookEmbedded;
  put_u8(body, coding);
  if (h.quant_mode == wire::kQuantModeMaxError) put_f64(body, h.max_error);
  // fps_code: 2 x fps for a whole fps, 2 x (fps x 1000) + 1 when that is whole, else 0
  // and the binary64.
  const double milli = h.fps * 1000.0;
  if (h.fps >= 1 && h.fps <= 1e6 && h.fps == std::floor(h.fps)) {
    put_varint(body, 2 * static_cast<std::uint64_t>(h.fps));
  } else if (milli >= 1 && milli <= 1e9 && milli == std::floor(milli) && milli / 1000.0 == h.fps) {
    put_varint(body, 2 * static_cast<std::uint64_t>(milli) + 1);
  } else {
    put_varint(body, 0);
    put_f64(body, h.fps);
  }
  put_varint(body, h.intra_period);
  put_le(body, h.codebook_id, 4);
  if (h.codebook_embedded()) {
    put_varint(body, h.codebook.size());
    body.insert(body.end(), h.codebook.begin(), h.codebook.end());
  }
  std::vector<std::uint8_t> descriptor;
  {
    codec::RangeEncoder rc(descriptor);
    DescriptorWriter side{rc};
    std::bitset<kFapCount> mask = h.fap_mask;
    std::string version = h.track_version.substr(0, codec::kMaxTrackVersionLength);
    std::string name = h.track_name.substr(0, codec::kMaxTrackNameLength);
    code_descriptor(side, mask, version, name);
    rc.finish();
  }
  put_varint(body, descriptor.size());
  body.insert(body.end(), descriptor.begin(), descriptor.end());
  if (h.codebook_check) put_le(body, *h.codebook_check, 8);
  if (h.version_minor >= wire::kVersionMinorRegionQuant) put_u8(body, h.region_quant);

  std::vector<std::uint8_t> out(wire::kStreamMagic.begin(), wire::kStreamMagic.end());
  put_u8(out, h.version_major);
  put_u8(out, h.version_minor);
  put_varint(out, body.size() + 4);
  out.insert(out.end(), body.begin(), body.end());
  put_le(out, crc32_of(out), 4);
  return out;
}

HeaderParse parse_stream_header(std::span<const std::uint8_t> bytes) {
  HeaderParse result;
  auto damaged = [&](std::string problem) {
    result.status = ParseStatus::kDamaged;
    result.problem = std::move(problem);
    return result;
  };
  const std::size_t magic = wire::kStreamMagic.size();
  const std::size_t compare = std::min(bytes.size(), magic);
  if (!std::equal(wire::kStreamMagic.begin(),
                  wire::kStreamMagic.begin() + static_cast<long>(compare), bytes.begin()))
    return damaged("stream_header magic \"FAPX\" expected");
  ByteReader fixed(bytes.subspan(compare));
  const auto major = static_cast<std::uint8_t>(fixed.le(1));
  const auto minor = static_cast<std::uint8_t>(fixed.le(1));
  bool malformed = false;
  const std::uint64_t length = fixed.varint(malformed);
  if (malformed) return damaged("malformed header_length");
  if (!fixed.ok() || compare < magic) return result;  // kNeedMore
  if (length < 4 || length > wire::kMaxHeaderLength)
    return damaged("header_length " + std::to_string(length) + " out of range");
  const std::size_t start = magic + fixed.position();
  if (bytes.size() - start < length) return result;  // kNeedMore
  const std::size_t total = start + static_cast<std::size_t>(length);
  const std::uint32_t stored_crc =
      static_cast<std::uint32_t>(ByteReader(bytes.subspan(total - 4, 4)).le(4));
  if (crc32_of(bytes.first(total - 4)) != stored_crc)
    return damaged("header_crc mismatch (damaged stream header)");
  if (major != wire::kVersionMajor)
    return damaged("bitstream version " + std::to_string(major) + "." + std::to_string(minor) +
                   " not supported (this decoder reads " + std::to_string(wire::kVersionMajor) +
                   ".x)");
  if (minor > wire::kVersionMinorNewest)
    return damaged("bitstream version " + std::to_string(major) + "." + std::to_string(minor) +
                   " is newer than this decoder (" + std::to_string(wire::kVersionMajor) + "." +
                   std::to_string(wire::kVersionMinorNewest) + ")");

  StreamHeader& h = result.header;
  h.version_major = major;
  h.version_minor = minor;
  ByteReader r(bytes.subspan(start, static_cast<std::size_t>(length) - 4));
  const auto coding = static_cast<std::uint8_t>(r.le(1));
  h.quant_mode = static_cast<std::uint8_t>(coding >> 7);
  h.fap_quant = static_cast<std::uint8_t>(coding & 0x1F);
  if (coding & kCodingPatternsOnly) h.flags |= wire::kFlagPatternsOnly;
  if (coding & kCodingCodebookEmbedded) h.flags |= wire::kFlagCodebookEmbedded;
  if (h.quant_mode == wire::kQuantModeMaxError) h.max_error = r.f64();
  const std::uint64_t fps_code = r.varint(malformed);
  if (fps_code == 0) {
    h.fps = r.f64();
  } else {
    h.fps = fps_code % 2 == 0 ? static_cast<double>(fps_code / 2)
                              : static_cast<double>(fps_code / 2) / 1000.0;
  }
  const std::uint64_t intra_period = r.varint(malformed);
  h.codebook_id = static_cast<std::uint32_t>(r.le(4));
  if (h.codebook_embedded()) {
    const auto codebook_length = static_cast<std::size_t>(
        std::min<std::uint64_t>(r.varint(malformed), wire::kMaxHeaderLength));
    auto codebook = r.take(codebook_length);
    h.codebook.assign(codebook.begin(), codebook.end());
  }
  const auto descriptor_length = static_cast<std::size_t>(
      std::min<std::uint64_t>(r.varint(malformed), wire::kMaxHeaderLength));
  auto descriptor = r.take(descriptor_length);
  if (minor >= wire::kVersionMinorCodebookCheck && !h.codebook_embedded())
    h.codebook_check = r.le(8);
  if (minor >= wire::kVersionMinorRegionQuant) h.region_quant = static_cast<std::uint8_t>(r.le(1));
  if (!r.ok() || malformed) return damaged("stream_header fields do not fit its header_length");
  if (h.codebook_check && codebook_id_of(*h.codebook_check) != h.codebook_id)
    return damaged("codebook_check does not end in codebook_id");
  if (h.region_quant > 31 || (h.region_quant != 0 && h.quant_mode != wire::kQuantModeFapQuant))
    return damaged("region_quant " + std::to_string(h.region_quant) +
                   " out of range (0, or 1..31 with quant_mode 0)");
  // Fields a newer minor version appended are skipped (the version rule).
  {
    codec::RangeDecoder rc(descriptor.data(), descriptor.data() + descriptor.size());
    DescriptorReader side{rc};
    if (!code_descriptor(side, h.fap_mask, h.track_version, h.track_name) || rc.corrupt())
      return damaged("stream_header descriptor does not decode (mask, version, name)");
  }
  if (!(h.fps > 0 && h.fps <= 1e6))
    return damaged("fps " + std::to_string(h.fps) + " out of range (0, 1e6]");
  if (h.quant_mode == wire::kQuantModeMaxError && !(h.max_error > 0 && h.max_error <= 1e6))
    return damaged("max_error out of range (0, 1e6]");
  if (intra_period < 1 || intra_period > wire::kMaxFramesPerPacket)
    return damaged("intra_period " + std::to_string(intra_period) + " out of range");
  h.intra_period = static_cast<std::uint32_t>(intra_period);
  result.status = ParseStatus::kOk;
  result.size = total;
  return result;
}

void write_packet(std::vector<std::uint8_t>& out, std::uint64_t first_frame,
                  std::uint32_t frame_count, std::span<const std::uint8_t> payload,
                  std::uint32_t intra_period, bool continuation) {
  const std::size_t start = out.size();
  const auto& sync = continuation ? wire::kPacketContinueSync : wire::kPacketSync;
  out.insert(out.end(), sync.begin(), sync.end());
  put_varint(out, payload.size());
  // packet_position: 2n = packet n of intra_period frames, the encoder's packets; 4n + 1,
  // then frame_count = a shorter one at the same place (the last); 4 x first_frame + 3,
  // then frame_count = anywhere else.
  const bool aligned = intra_period > 0 && first_frame % intra_period == 0;
  if (aligned && frame_count == intra_period) {
    put_varint(out, 2 * (first_frame / intra_period));
  } else {
    put_varint(out, aligned ? 4 * (first_frame / intra_period) + 1 : 4 * first_frame + 3);
    put_varint(out, frame_count);
  }
  out.insert(out.end(), payload.begin(), payload.end());
  const std::uint32_t crc =
      crc32_of(std::span<const std::uint8_t>(out).subspan(start, out.size() - start));
  put_le(out, crc, 4);
}

PacketParse parse_packet(std::span<const std::uint8_t> bytes, std::uint32_t intra_period) {
  PacketParse result;
  auto damaged = [&](std::string problem) {
    result.status = ParseStatus::kDamaged;
    result.problem = std::move(problem);
    return result;
  };
  if (bytes.size() < wire::kPacketSync.size()) return result;
  const bool continuation =
      std::equal(wire::kPacketContinueSync.begin(), wire::kPacketContinueSync.end(), bytes.begin());
  if (!continuation &&
      !std::equal(wire::kPacketSync.begin(), wire::kPacketSync.end(), bytes.begin()))
    return damaged("packet_sync expected");
  ByteReader r(bytes.subspan(wire::kPacketSync.size()));
  bool malformed = false;
  const std::uint64_t length = r.varint(malformed);
  const std::uint64_t position = r.varint(malformed);
  const bool counted = (position & 1) != 0;
  const std::uint64_t count = counted ? r.varint(malformed) : intra_period;
  if (!r.ok() && !malformed) return result;  // kNeedMore
  if (malformed) return damaged("malformed varint in packet header");
  if (length > wire::kMaxPacketLength)
    return damaged("packet_length " + std::to_string(length) + " out of range");
  if (count < 1 || count > wire::kMaxFramesPerPacket)
    return damaged("frame_count " + std::to_string(count) + " out of range 1.." +
                   std::to_string(wire::kMaxFramesPerPacket));
  const std::size_t header = wire::kPacketSync.size() + r.position();
  const std::size_t total = header + static_cast<std::size_t>(length) + 4;
  if (bytes.size() < total) return result;  // kNeedMore
  const std::uint32_t stored =
      static_cast<std::uint32_t>(ByteReader(bytes.subspan(total - 4)).le(4));
  if (crc32_of(bytes.first(total - 4)) != stored) return damaged("packet_crc mismatch");
  result.status = ParseStatus::kOk;
  const std::uint64_t period = intra_period;
  result.packet.first_frame = !counted              ? position / 2 * period
                              : (position & 3) == 1 ? position / 4 * period
                                                    : position / 4;
  result.packet.frame_count = static_cast<std::uint32_t>(count);
  result.packet.payload = bytes.subspan(header, static_cast<std::size_t>(length));
  result.packet.size = total;
  result.packet.continuation = continuation;
  return result;
}

}  // namespace fapx::codec

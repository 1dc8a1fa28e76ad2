// fapx public API: the .fapx codec. Encode a track whole or one frame at a time (bytes come
// out a packet at a time), decode a stream whole or as its bytes arrive, and read what a
// stream's header and a codebook say. Errors: std::runtime_error with a one-line message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fapx/track.h"
#include "fapx/version.h"

namespace fapx::api {

// The motion patterns encoder and decoder share. Cheap to copy (shared, immutable).
class Codebook {
 public:
  struct Region {
    std::string name;       // "jaw", "eyebrow", ...
    std::vector<int> faps;  // the FAPs of the region
    int patterns = 0;       // motion patterns learned for it
  };

  static Codebook builtin();                                // the one compiled in
  static Codebook load(const std::filesystem::path& path);  // a .fapp file

  std::uint64_t hash() const;  // names the codebook in streams that do not embed it
  std::string description() const;
  std::vector<Region> regions() const;

  struct Impl;  // opaque: the library's side
  const Impl& impl() const { return *impl_; }

 private:
  explicit Codebook(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
};

struct EncodeOptions {
  int quant = 1;                    // 0..31: every FAP within QP[fap] x quant / 2 (0: lossless)
  std::optional<double> max_error;  // one bound in FAPU for every FAP, instead of quant
  bool patterns_only = false;       // pattern + representative per region: the lowest rate
  // Patterns-only: every region of every frame within this many millimetres of the input at
  // its worst vertex, on `face`, with a residual where the patterns do not reach
  // (spec/bitstream.md 11.1; `fapx encode --max-visual-error`). 0: no bound, the paper's
  // patterns-only stream, whose errors can be plainly visible.
  double max_visual_error = 1.0;
  std::string face = "default";  // the face of the bound: "default" or a CANDIDE-3 .wfm path
  int intra_period = 0;          // frames per packet; 0: one second
  bool embed_codebook = false;   // else the stream names the codebook by hash
};

// What a stream's header says.
struct StreamInfo {
  Version version;
  std::string track_version;
  std::string name;
  double fps = 0;
  int fap_quant = 0;
  int region_quant = 0;  // 2.3: the quantiser of the codebook regions' FAPs when not fap_quant
  std::optional<double> max_error;
  bool patterns_only = false;
  bool codebook_embedded = false;
  std::uint64_t codebook_hash = 0;
  int intra_period = 0;
  std::vector<std::string> regions;
};

// Per decoded frame.
struct FrameStats {
  std::uint32_t bits = 0;          // what the frame cost in the stream
  bool intra = false;              // first frame of its packet
  bool concealed = false;          // a copy of the last good frame (DecodeOptions::conceal)
  std::vector<int> pattern_index;  // per codebook region, -1 when not coded
};

// Frames in, bytes out: the stream header with the first frame, then each packet as soon as
// its last frame is in.
class Encoder {
 public:
  Encoder(const TrackHeader& track, const EncodeOptions& options = {},
          const Codebook& codebook = Codebook::builtin());
  ~Encoder();
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;

  // Appends to out the bytes that became ready.
  void push(const Frame& frame, long frame_number, std::vector<std::uint8_t>& out);
  // Closes the last packet.
  void finish(std::vector<std::uint8_t>& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DecodeOptions {
  std::optional<Codebook> codebook;  // for streams that name a codebook other than the built-in
  bool conceal = false;              // hold the last good frame over frames of damaged packets
};

// Bytes in as they arrive, frames out as soon as their packet is complete. A damaged
// packet is reported in warnings() and skipped.
class Decoder {
 public:
  using FrameSink = std::function<void(const Frame& frame, long frame_number, const FrameStats&)>;
  Decoder(const std::string& source, FrameSink sink, const DecodeOptions& options = {});
  ~Decoder();
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  void feed(std::span<const std::uint8_t> bytes);
  void finish();  // end of input; throws when no stream header was found

  bool has_info() const;    // the stream header has been read
  StreamInfo info() const;  // once has_info()
  const std::vector<std::string>& warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whole-track forms.
std::vector<std::uint8_t> encode(const Track& track, const EncodeOptions& options = {},
                                 const Codebook& codebook = Codebook::builtin());
Track decode(std::span<const std::uint8_t> bytes, const std::string& source = "<memory>",
             const DecodeOptions& options = {});

}  // namespace fapx::api

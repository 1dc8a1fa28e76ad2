#include "fapx/codec.h"

#include "api/convert.h"
#include "codec/codec.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "patterns/codebook.h"
#include "player/face/visual_model.h"

namespace fapx::api {

// Either the built-in codebook (not owned) or one loaded from a file.
struct Codebook::Impl {
  const fapx::Codebook* codebook = nullptr;
  fapx::Codebook loaded;
};

Codebook::Codebook(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

Codebook Codebook::builtin() {
  static const std::shared_ptr<const Impl> impl = [] {
    auto i = std::make_shared<Impl>();
    i->codebook = &fapx::default_codebook();
    return i;
  }();
  return Codebook(impl);
}

Codebook Codebook::load(const std::filesystem::path& path) {
  auto impl = std::make_shared<Impl>();
  impl->loaded = fapx::load_codebook(path);
  impl->codebook = &impl->loaded;
  return Codebook(std::move(impl));
}

std::uint64_t Codebook::hash() const { return fapx::codebook_hash(*impl_->codebook); }
std::string Codebook::description() const { return impl_->codebook->description; }

std::vector<Codebook::Region> Codebook::regions() const {
  std::vector<Region> out;
  for (const fapx::PatternRegion& r : impl_->codebook->regions)
    out.push_back({r.name, r.faps, static_cast<int>(r.patterns.size())});
  return out;
}

namespace {

fapx::EncodeOptions to_internal(const EncodeOptions& o) {
  fapx::EncodeOptions out;
  out.quant = o.quant;
  out.max_error = o.max_error;
  out.patterns_only = o.patterns_only;
  out.max_visual_error = o.max_visual_error;
  if (o.patterns_only && o.max_visual_error > 0) {
    const std::unique_ptr<fapx::Face> face = fapx::make_face(o.face);
    out.visual_model =
        std::make_shared<const fapx::VisualModel>(fapx::build_visual_model(*face, o.face));
  }
  out.intra_period = o.intra_period;
  out.embed_codebook = o.embed_codebook;
  return out;
}

FrameStats to_public(const fapx::FrameInfo& info) {
  return {info.bits, info.intra, info.concealed, info.pattern_index};
}

StreamInfo to_public(const fapx::StreamDescription& d) {
  StreamInfo out;
  out.version = {d.version_major, d.version_minor};
  out.track_version = d.track.version;
  out.name = d.track.name;
  out.fps = d.track.fps;
  out.fap_quant = d.fap_quant;
  out.region_quant = d.region_quant;
  out.max_error = d.max_error;
  out.patterns_only = d.patterns_only;
  out.codebook_embedded = d.codebook_embedded;
  out.codebook_hash = d.codebook_hash;
  out.intra_period = d.intra_period;
  out.regions = d.region_names;
  return out;
}

}  // namespace

struct Encoder::Impl {
  Impl(const TrackHeader& track, const EncodeOptions& options, const Codebook& book)
      : codebook(book),
        encoder(fapx::TrackInfo{track.version, track.name, track.fps}, *book.impl().codebook,
                to_internal(options)) {
    encoder.set_keep_frame_info(false);
  }
  Codebook codebook;  // keeps a loaded codebook alive as long as the encoder
  fapx::StreamEncoder encoder;
};

Encoder::Encoder(const TrackHeader& track, const EncodeOptions& options, const Codebook& codebook)
    : impl_(std::make_unique<Impl>(track, options, codebook)) {}
Encoder::~Encoder() = default;

void Encoder::push(const Frame& frame, long frame_number, std::vector<std::uint8_t>& out) {
  impl_->encoder.push(detail::to_internal(frame), frame_number, out);
}

void Encoder::finish(std::vector<std::uint8_t>& out) { impl_->encoder.finish(out); }

struct Decoder::Impl {
  Impl(const std::string& source, FrameSink s, const DecodeOptions& options)
      : codebook(options.codebook),
        sink(std::move(s)),
        decoder(source,
                fapx::DecodeOptions{codebook ? codebook->impl().codebook : nullptr, options.conceal,
                                    false},
                [this](const fapx::FapFrame& frame, long number, std::uint64_t,
                       const fapx::FrameInfo& info) {
                  sink(detail::to_public(frame), number, to_public(info));
                }) {}
  std::optional<Codebook> codebook;
  FrameSink sink;
  fapx::StreamDecoder decoder;
};

Decoder::Decoder(const std::string& source, FrameSink sink, const DecodeOptions& options)
    : impl_(std::make_unique<Impl>(source, std::move(sink), options)) {}
Decoder::~Decoder() = default;

void Decoder::feed(std::span<const std::uint8_t> bytes) { impl_->decoder.feed(bytes); }
void Decoder::finish() { impl_->decoder.finish(); }
bool Decoder::has_info() const { return impl_->decoder.has_header(); }
StreamInfo Decoder::info() const { return to_public(impl_->decoder.description()); }
const std::vector<std::string>& Decoder::warnings() const { return impl_->decoder.warnings(); }

std::vector<std::uint8_t> encode(const Track& track, const EncodeOptions& options,
                                 const Codebook& codebook) {
  return fapx::encode_track(detail::to_internal(track), *codebook.impl().codebook,
                            to_internal(options));
}

Track decode(std::span<const std::uint8_t> bytes, const std::string& source,
             const DecodeOptions& options) {
  const fapx::Codebook* external = options.codebook ? options.codebook->impl().codebook : nullptr;
  return detail::to_public(fapx::decode_stream(bytes, source, external, options.conceal).track);
}

}  // namespace fapx::api

#include "player/playback/frame_source.h"

#include <cstring>
#include <istream>

#include "codec/decoder.h"
#include "codec/mpeg4/track_file.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/fap_file.h"
#include "core/live_input.h"
#include "net/rtp_frame_source.h"

namespace fapx {

namespace {

constexpr char kFapxMagic[4] = {'F', 'A', 'P', 'X'};
// How long the reading thread waits for bytes before it looks whether it should stop.
constexpr int kPollMs = 50;

bool starts_with_magic(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= 4 && std::memcmp(bytes.data(), kFapxMagic, 4) == 0;
}

}  // namespace

BufferedFrameSource::BufferedFrameSource(std::string name) : name_(std::move(name)) {}

BufferedFrameSource::~BufferedFrameSource() { stop(); }

std::vector<std::string> BufferedFrameSource::region_names() const {
  std::lock_guard lock(mutex_);
  return region_names_;
}

std::size_t BufferedFrameSource::available() const {
  std::lock_guard lock(mutex_);
  return frames_.size();
}

bool BufferedFrameSource::complete() const {
  std::lock_guard lock(mutex_);
  return complete_;
}

void BufferedFrameSource::get(std::size_t index, FapFrame* frame, FrameInfo* info) const {
  std::lock_guard lock(mutex_);
  if (index >= frames_.size())
    throw Error(name_ + ": frame " + std::to_string(index) + " is not available");
  if (frame) *frame = frames_[index];
  if (info) *info = info_[index];
}

std::string BufferedFrameSource::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

std::vector<std::string> BufferedFrameSource::warnings() const {
  std::lock_guard lock(mutex_);
  return warnings_;
}

void BufferedFrameSource::wait_until_complete() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return complete_; });
  if (!error_.empty()) throw Error(error_);
}

void BufferedFrameSource::set_stream(double fps, bool fapx, std::vector<std::string> names) {
  fps_ = fps;
  fapx_ = fapx;
  std::lock_guard lock(mutex_);
  region_names_ = std::move(names);
}

void BufferedFrameSource::push(const FapFrame& frame, const FrameInfo& info) {
  {
    std::lock_guard lock(mutex_);
    frames_.push_back(frame);
    info_.push_back(info);
  }
  changed_.notify_all();
}

void BufferedFrameSource::finish(std::string error, std::vector<std::string> warnings) {
  {
    std::lock_guard lock(mutex_);
    complete_ = true;
    error_ = std::move(error);
    warnings_.insert(warnings_.end(), warnings.begin(), warnings.end());
  }
  changed_.notify_all();
}

void BufferedFrameSource::start(std::function<void()> read,
                                std::function<std::vector<std::string>()> warnings) {
  reader_ = std::thread([this, read = std::move(read), warnings = std::move(warnings)] {
    std::string error;
    try {
      read();
    } catch (const std::exception& e) {
      if (!stopping()) error = e.what();
    }
    finish(error, warnings ? warnings() : std::vector<std::string>{});
  });
}

void BufferedFrameSource::stop() {
  stop_ = true;
  if (reader_.joinable()) reader_.join();
}

namespace {

// Standard input, .fap text: FapReader over the bytes as they arrive.
class LiveFapSource : public BufferedFrameSource {
 public:
  LiveFapSource(std::unique_ptr<LiveInput> input, std::vector<std::uint8_t> prefix)
      : BufferedFrameSource(input->name()),
        input_(std::move(input)),
        buffer_(*input_, std::move(prefix), &stop_flag()),
        stream_(&buffer_),
        reader_(stream_, name()) {  // reads the header now
    set_stream(reader_.header().fps, false, {});
    start(
        [this] {
          while (!stopping()) {
            auto frame = reader_.next();
            if (!frame) break;
            push(*frame, FrameInfo{});
          }
        },
        [this] { return reader_.warnings(); });
  }
  ~LiveFapSource() override { stop(); }

 private:
  std::unique_ptr<LiveInput> input_;
  LiveInputBuffer buffer_;
  std::istream stream_;
  FapReader reader_;
};

// Standard input, .fapx: the streaming decoder fed with whatever bytes have arrived; each
// frame is pushed the moment its packet is complete.
class LiveFapxSource : public BufferedFrameSource {
 public:
  LiveFapxSource(std::unique_ptr<LiveInput> input, std::vector<std::uint8_t> prefix,
                 const SourceOptions& options)
      : BufferedFrameSource(input->name()),
        input_(std::move(input)),
        codebook_(options.codebook),
        // The player shows no per-element bits.
        decoder_(name(), DecodeOptions{codebook_.get(), false, false},
                 [this](const FapFrame& frame, long, std::uint64_t, const FrameInfo& info) {
                   push(frame, info);
                 }) {
    decoder_.feed(prefix);
    while (!decoder_.has_header()) {
      const auto got = input_->read_some();
      if (got.empty()) {
        decoder_.finish();  // throws: no stream header
        throw Error(name() + ": no .fapx stream header");
      }
      decoder_.feed(got);
    }
    set_stream(decoder_.description().track.fps, true, decoder_.description().region_names);
    start(
        [this] {
          while (!stopping()) {
            const auto got = input_->read_some(kPollMs);
            if (!got.empty()) decoder_.feed(got);
            if (input_->at_end()) {
              decoder_.finish();
              break;
            }
          }
        },
        [this] { return decoder_.warnings(); });
  }
  ~LiveFapxSource() override { stop(); }

 private:
  std::unique_ptr<LiveInput> input_;
  std::shared_ptr<const Codebook> codebook_;
  StreamDecoder decoder_;
};

std::unique_ptr<FrameSource> from_track(const std::string& name, const FapReadResult& result) {
  auto source = std::make_unique<BufferedFrameSource>(name);
  source->set_stream(result.track.fps, false, {});
  for (const FapFrame& frame : result.track.frames) source->push(frame, FrameInfo{});
  source->finish("", result.warnings);
  return source;
}

std::unique_ptr<FrameSource> open_live(const std::filesystem::path& path,
                                       const SourceOptions& options) {
  auto input = std::make_unique<LiveInput>(path);
  // The first four bytes tell .fapx from .fap text; a pipe may hand them over one by one.
  std::vector<std::uint8_t> prefix;
  while (prefix.size() < 4) {
    const auto got = input->read_some();
    if (got.empty()) break;
    prefix.insert(prefix.end(), got.begin(), got.end());
  }
  if (starts_with_magic(prefix)) {
    return std::make_unique<LiveFapxSource>(std::move(input), std::move(prefix), options);
  }
  if (mpeg4::sniff_track_format(prefix) == mpeg4::TrackFormat::kFba) {
    // An FBA stream (.fba): read to its end, then decoded whole.
    for (auto got = input->read_some(); !got.empty(); got = input->read_some())
      prefix.insert(prefix.end(), got.begin(), got.end());
    return from_track(input->name(), mpeg4::read_track_bytes(prefix, input->name()));
  }
  return std::make_unique<LiveFapSource>(std::move(input), std::move(prefix));
}

std::unique_ptr<FrameSource> open_fapx_bytes(const std::vector<std::uint8_t>& bytes,
                                             const std::string& name,
                                             const SourceOptions& options) {
  auto source = std::make_unique<BufferedFrameSource>(name);
  DecodedStream decoded = decode_stream(bytes, name, options.codebook.get());
  source->set_stream(decoded.track.fps, true, decoded.stats.region_names);
  for (size_t i = 0; i < decoded.track.frames.size(); ++i) {
    source->push(decoded.track.frames[i], i < decoded.info.size() ? decoded.info[i] : FrameInfo{});
  }
  source->finish("", decoded.warnings);
  return source;
}

}  // namespace

std::unique_ptr<FrameSource> open_whole_source(const std::filesystem::path& input,
                                               const std::filesystem::path& codebook_path,
                                               std::ostream& warnings) {
  SourceOptions options;
  if (!codebook_path.empty())
    options.codebook = std::make_shared<const Codebook>(load_codebook(codebook_path));
  std::unique_ptr<FrameSource> source = FrameSource::open(input, options);
  source->wait_until_complete();
  for (const std::string& warning : source->warnings())
    warnings << "fapx: warning: " << warning << "\n";
  return source;
}

std::unique_ptr<FrameSource> FrameSource::open(const std::filesystem::path& path,
                                               const SourceOptions& options) {
  if (path == "-") return open_live(path, options);
  if (path.string().starts_with("rtp://")) return net::open_rtp_source(path.string());
  // .fap text or an FBA stream (.fba), told apart by content.
  if (path.extension() == ".fap") return from_track(path.string(), mpeg4::read_track_file(path));
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  if (starts_with_magic(bytes)) return open_fapx_bytes(bytes, path.string(), options);
  if (path.extension() == ".fapx") {
    throw Error(path.string() + ":0: expected the .fapx magic \"FAPX\" at byte offset 0");
  }
  // Any other name: a .fap text or an FBA stream (.fba), told apart by content.
  return from_track(path.string(), mpeg4::read_track_bytes(bytes, path.string()));
}

}  // namespace fapx

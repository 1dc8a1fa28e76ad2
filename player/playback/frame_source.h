// Where the player's frames come from: a .fap file, a .fapx stream, or standard input ("-",
// either format, sniffed by the "FAPX" magic). Standard input is read live by a reading
// thread (core/live_input.h: whatever bytes have arrived), so each frame is there as soon as
// its packet (or, for .fap text, its line) is complete. Owner: player.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "codec/codec.h"
#include "core/frame.h"
#include "patterns/codebook.h"

namespace fapx {

struct SourceOptions {
  // The codebook for .fapx streams that name one they do not embed (nullptr: only the
  // built-in codebook is known).
  std::shared_ptr<const Codebook> codebook;
};

class FrameSource {
 public:
  // Throws fapx::Error naming the file when it cannot be read or decoded. For "-", the
  // header is read before returning (so fps is known); the frames follow in the background.
  static std::unique_ptr<FrameSource> open(const std::filesystem::path& path,
                                           const SourceOptions& options = {});
  virtual ~FrameSource() = default;

  virtual const std::string& name() const = 0;
  virtual double fps() const = 0;
  virtual bool is_fapx() const = 0;  // frames carry bits and pattern indices
  // Codebook region names, in FrameInfo::pattern_index order (empty for .fap).
  virtual std::vector<std::string> region_names() const = 0;
  virtual std::size_t available() const = 0;  // frames that can be asked for now
  virtual bool complete() const = 0;          // no more frames will come
  // Copies frame index (< available()) and its info (bits 0 and no patterns for .fap).
  virtual void get(std::size_t index, FapFrame* frame, FrameInfo* info) const = 0;
  // A reading error that ended a live stream early ("" if none), and decoder warnings.
  virtual std::string error() const = 0;
  virtual std::vector<std::string> warnings() const = 0;
  // Blocks until complete(); then throws the live reader's error, if any.
  virtual void wait_until_complete() = 0;
};

// The whole of a track or stream, for the headless verbs (render, export): opened with the
// .fapp codebook at codebook_path (empty: only the built-in one), read to its end, and the
// decoder's warnings written to `warnings`, a line each.
std::unique_ptr<FrameSource> open_whole_source(const std::filesystem::path& input,
                                               const std::filesystem::path& codebook_path,
                                               std::ostream& warnings);

// Frames kept in memory: filled at once (a file), or while playing by a reading thread (a
// live stream; a network receiver is one more subclass). The reading thread runs the
// function given to start(), calls push() per frame, and must return within about 100 ms
// once stopping() is true; finish() is called for it when it returns (with the message of
// what it threw, unless it was asked to stop). A subclass with members the thread uses
// calls stop() first thing in its destructor.
class BufferedFrameSource : public FrameSource {
 public:
  explicit BufferedFrameSource(std::string name);
  ~BufferedFrameSource() override;
  BufferedFrameSource(const BufferedFrameSource&) = delete;
  BufferedFrameSource& operator=(const BufferedFrameSource&) = delete;

  const std::string& name() const override { return name_; }
  double fps() const override { return fps_; }
  bool is_fapx() const override { return fapx_; }
  std::vector<std::string> region_names() const override;
  std::size_t available() const override;
  bool complete() const override;
  void get(std::size_t index, FapFrame* frame, FrameInfo* info) const override;
  std::string error() const override;
  std::vector<std::string> warnings() const override;
  void wait_until_complete() override;

  // Before start() (or before the first push() of a file): what the stream header says.
  void set_stream(double fps, bool fapx, std::vector<std::string> region_names);
  void push(const FapFrame& frame, const FrameInfo& info);
  void finish(std::string error, std::vector<std::string> warnings);

 protected:
  // Runs read on the reading thread; warnings is asked for the reader's warnings
  // when read returns.
  void start(std::function<void()> read, std::function<std::vector<std::string>()> warnings);
  void stop();  // asks the reading thread to stop and waits for it
  bool stopping() const { return stop_.load(); }
  const std::atomic<bool>& stop_flag() const { return stop_; }

 private:
  std::string name_;
  double fps_ = 25.0;
  bool fapx_ = false;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<FapFrame> frames_;
  std::vector<FrameInfo> info_;
  std::vector<std::string> region_names_;
  std::vector<std::string> warnings_;
  std::string error_;
  bool complete_ = false;
  std::atomic<bool> stop_{false};
  std::thread reader_;
};

}  // namespace fapx

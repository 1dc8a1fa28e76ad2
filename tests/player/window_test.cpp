// fapx play in a real window, under Xvfb (a virtual X display): it opens, plays, and what
// the window shows at frame N is the headless render of frame N. Without xvfb-run the test
// skips and says so.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "codec/codec.h"
#include "common/test_data.h"
#include "core/atomic_file.h"
#include "core/fap_file.h"
#include "patterns/codebook.h"
#include "player/image.h"
#include "player/playback/render_job.h"

namespace fapx {
namespace {

namespace fs = std::filesystem;

const fs::path kFapx = testing::binary_dir() / "cli" / "fapx";

std::string find_in_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string paths = path;
  size_t start = 0;
  while (start <= paths.size()) {
    const size_t end = paths.find(':', start);
    const fs::path candidate =
        fs::path(paths.substr(start, end == std::string::npos ? std::string::npos : end - start)) /
        program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

// SDL's system libraries (dbus, X11) keep allocations until exit, which LeakSanitizer
// reports as leaks of the fapx process under a sanitizer build; they are not ours, so the
// play runs keep every other sanitizer check but not leak detection.
const std::string kNoLeakCheck = "ASAN_OPTIONS=detect_leaks=0 ";

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class WindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fapx_window_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    Track track;
    track.fps = 25;
    for (int f = 0; f < 20; ++f) {
      FapFrame frame;
      frame.set(3, 30.0 * f);     // the jaw opens
      frame.set(49, 3000.0 * f);  // the head turns
      track.frames.push_back(frame);
    }
    track_ = track;
    write_fap_file(dir_ / "track.fap", track);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  Track track_;
};

TEST_F(WindowTest, WithoutADisplayPointsToRender) {
  const fs::path log = dir_ / "log.txt";
  const int code =
      run(kNoLeakCheck + "env -u DISPLAY -u WAYLAND_DISPLAY -u SDL_VIDEODRIVER " + kFapx.string() +
          " play " + (dir_ / "track.fap").string() + " 2> " + log.string());
  EXPECT_EQ(code, 1);
  const auto bytes = read_file_bytes(log);
  const std::string message(bytes.begin(), bytes.end());
  EXPECT_NE(message.find("no display"), std::string::npos) << message;
  EXPECT_NE(message.find("fapx render"), std::string::npos) << message;
}

TEST_F(WindowTest, ScreenshotMatchesTheHeadlessRender) {
  const std::string xvfb = find_in_path("xvfb-run");
  if (xvfb.empty()) GTEST_SKIP() << "xvfb-run not found on PATH: window test skipped";
  const fs::path shot = dir_ / "shot.png";
  const int code = run(kNoLeakCheck + xvfb + " -a -s '-screen 0 640x480x24' " + kFapx.string() +
                       " play " + (dir_ / "track.fap").string() +
                       " --size 160x120 --no-overlay --screenshot-at 12 --screenshot-file " +
                       shot.string() + " --quit-after 2>&1");
  ASSERT_EQ(code, 0);
  RenderJob job{.input = dir_ / "track.fap",
                .output = (dir_ / "ref_%02d.png").string(),
                .width = 160,
                .height = 120,
                .first = 12,
                .last = 13,
                .quiet = true};
  run_render_job(job);
  const Image window = read_png(shot);
  const Image headless = read_png(dir_ / "ref_12.png");
  ASSERT_EQ(window.width, 160);
  ASSERT_EQ(window.height, 120);
  int worst = 0;
  for (size_t i = 0; i < window.rgba.size(); ++i) {
    worst = std::max(worst, std::abs(window.rgba[i] - headless.rgba[i]));
  }
  EXPECT_LE(worst, 2) << "the window shows something else than the headless render";
  // And it is not frame 11 or 13 by accident: neighbouring frames differ.
  job.first = 11;
  job.last = 12;
  run_render_job(job);
  EXPECT_NE(read_png(dir_ / "ref_11.png").rgba, window.rgba);
}

// A .fapx with a WAV beside it (played on SDL's dummy audio device), the overlay on.
TEST_F(WindowTest, PlaysFapxWithAudioAndOverlay) {
  const std::string xvfb = find_in_path("xvfb-run");
  if (xvfb.empty()) GTEST_SKIP() << "xvfb-run not found on PATH: window test skipped";
  write_bytes_atomically(dir_ / "track.fapx",
                         encode_track(track_, default_codebook(), EncodeOptions{}));
  // One second of a quiet 440 Hz tone, 16-bit mono PCM at 8 kHz.
  const int rate = 8000, samples = 8000;
  std::ofstream wav(dir_ / "tone.wav", std::ios::binary);
  auto u32 = [&](std::uint32_t v) { wav.write(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](std::uint16_t v) { wav.write(reinterpret_cast<const char*>(&v), 2); };
  wav << "RIFF";
  u32(36 + samples * 2);
  wav << "WAVEfmt ";
  u32(16), u16(1), u16(1), u32(rate), u32(rate * 2), u16(2), u16(16);
  wav << "data";
  u32(samples * 2);
  for (int i = 0; i < samples; ++i) {
    u16(static_cast<std::uint16_t>(
        static_cast<std::int16_t>(1000 * std::sin(2 * M_PI * 440 * i / rate))));
  }
  wav.close();
  const fs::path shot = dir_ / "shot.png";
  const int code =
      run(kNoLeakCheck + "SDL_AUDIODRIVER=dummy " + xvfb + " -a -s '-screen 0 640x480x24' " +
          kFapx.string() + " play " + (dir_ / "track.fapx").string() + " --audio " +
          (dir_ / "tone.wav").string() + " --size 200x150 --screenshot-at 15 --screenshot-file " +
          shot.string() + " --quit-after 2>&1");
  ASSERT_EQ(code, 0);
  const Image window = read_png(shot);
  // The overlay's white text sits in the top-left corner.
  int bright = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 100; ++x) bright += window.pixel(x, y)[0] > 200;
  }
  EXPECT_GT(bright, 50);
}

}  // namespace
}  // namespace fapx

#include "player/playback/render_job.h"

#include <charconv>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/error_kinds.h"
#include "patterns/codebook.h"
#include "player/face/obj_writer.h"
#include "player/image.h"
#include "player/playback/frame_source.h"
#include "player/playback/overlay.h"
#include "player/playback/scene.h"
#include "player/raster/y4m.h"

namespace fapx {

namespace {

bool parse_long(std::string_view text, long* value) {
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

bool ends_with(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

enum class OutputKind { kY4m, kOnePng, kFolder, kPattern };

// What -o names; refuses a kind render cannot write (.mp4, .jpg, ...) before any work.
OutputKind output_kind(const std::string& output) {
  if (output == "-" || ends_with(output, ".y4m")) return OutputKind::kY4m;
  if (output.find('%') != std::string::npos) return OutputKind::kPattern;
  std::error_code ec;
  if (ends_with(output, "/") || std::filesystem::is_directory(output, ec))
    return OutputKind::kFolder;
  const std::string extension = std::filesystem::path(output).extension().string();
  if (extension == ".png") return OutputKind::kOnePng;
  if (extension.empty()) return OutputKind::kFolder;  // made when the frames are ready
  throw UsageError("-o " + output + ": render cannot write " + extension +
                   " files; it writes a .y4m video (ffmpeg converts it), one .png, a folder of "
                   "PNGs, or a pattern such as frames/frame_%05d.png");
}

void make_folder(const std::filesystem::path& folder) {
  if (folder.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw OutputError(folder.string() + ": cannot create folder: " + ec.message());
}

}  // namespace

void parse_size(const std::string& text, int* width, int* height) {
  const size_t x = text.find('x');
  long w = 0, h = 0;
  if (x == std::string::npos || !parse_long(std::string_view(text).substr(0, x), &w) ||
      !parse_long(std::string_view(text).substr(x + 1), &h) || w < 1 || h < 1 || w > 8192 ||
      h > 8192) {
    throw UsageError("--size: expected WIDTHxHEIGHT with each 1..8192, got \"" + text + "\"");
  }
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
}

void parse_frame_range(const std::string& text, long* first, long* last) {
  const size_t colon = text.find(':');
  const std::string_view view(text);
  long a = 0, b = -1;
  bool ok = true;
  if (colon == std::string::npos) {
    ok = parse_long(view, &a);
    b = a + 1;
  } else {
    if (colon > 0) ok = parse_long(view.substr(0, colon), &a);
    if (ok && colon + 1 < text.size()) ok = parse_long(view.substr(colon + 1), &b);
  }
  if (!ok || a < 0 || (b >= 0 && b <= a)) {
    throw UsageError("--frames: expected A:B with 0 <= A < B (either may be left out), got \"" +
                     text + "\"");
  }
  *first = a;
  *last = b;
}

std::string png_name(const std::string& output, long index) {
  std::string pattern = output;
  std::error_code ec;
  if (ends_with(pattern, "/") || std::filesystem::is_directory(pattern, ec)) {
    if (!ends_with(pattern, "/")) pattern += "/";
    pattern += "frame_%05d.png";
  }
  // One integer conversion, %d or %0Nd; "%%" is a literal percent sign.
  std::string name;
  int conversions = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      name += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      name += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    int width = 0;
    bool zero = false;
    if (j < pattern.size() && pattern[j] == '0') {
      zero = true;
      ++j;
    }
    while (j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9' && width < 10) {
      width = width * 10 + (pattern[j] - '0');
      ++j;
    }
    if (j >= pattern.size() || pattern[j] != 'd' || width > 9) {
      throw Error("-o " + output + ": expected %d or %0Nd (N <= 9) in the file name pattern");
    }
    std::string digits = std::to_string(index);
    if (static_cast<int>(digits.size()) < width) {
      digits.insert(0, static_cast<size_t>(width) - digits.size(), zero ? '0' : ' ');
    }
    name += digits;
    ++conversions;
    i = j;
  }
  if (conversions != 1) {
    throw Error("-o " + output +
                ": expected a .y4m file, a directory, or a pattern with one %d such as "
                "frames/frame_%05d.png");
  }
  return name;
}

std::array<std::uint8_t, 3> parse_background(const std::string& text) {
  std::string_view hex(text);
  if (!hex.empty() && hex.front() == '#') hex.remove_prefix(1);
  std::array<std::uint8_t, 3> rgb{};
  bool ok = hex.size() == 6;
  for (std::size_t i = 0; ok && i < 3; ++i) {
    unsigned value = 0;
    const char* begin = hex.data() + 2 * i;
    const auto result = std::from_chars(begin, begin + 2, value, 16);
    ok = result.ec == std::errc() && result.ptr == begin + 2;
    rgb[i] = static_cast<std::uint8_t>(value);
  }
  if (!ok) {
    throw UsageError("--background: expected a colour as RRGGBB in hex (such as 00ff00), got \"" +
                     text + "\"");
  }
  return rgb;
}

long run_render_job(const RenderJob& job) {
  const OutputKind kind = output_kind(job.output);
  const bool y4m = kind == OutputKind::kY4m;
  if (kind == OutputKind::kPattern) png_name(job.output, 0);  // reject a bad pattern now
  std::optional<std::array<std::uint8_t, 3>> background;
  if (!job.background.empty()) background = parse_background(job.background);
  const std::unique_ptr<FrameSource> source = open_whole_source(job.input, job.codebook, std::cerr);
  const long total = static_cast<long>(source->available());
  const long first = job.first;
  const long last = job.last < 0 ? total : std::min(job.last, total);
  if (first >= last) {
    throw Error(job.input.string() + ": frames " + std::to_string(job.first) + ":" +
                (job.last < 0 ? std::string() : std::to_string(job.last)) + " select nothing of " +
                std::to_string(total) + " frames");
  }
  if (kind == OutputKind::kOnePng && last - first != 1) {
    throw UsageError("-o " + job.output + ": one .png holds one frame, and the selection has " +
                     std::to_string(last - first) +
                     "; pick one with --frames N, or write a folder (-o frames/)");
  }
  FaceScene scene(job.face, job.samples_per_pixel);
  if (background) scene.set_background(*background);
  const std::vector<std::string> regions = source->region_names();
  Image image;
  FapFrame frame;
  FrameInfo info;
  UnidirectionalWarning unidirectional;
  auto draw = [&](long index) {
    source->get(static_cast<size_t>(index), &frame, &info);
    const std::string warning = unidirectional.check(frame, job.input.string());
    if (!warning.empty()) std::cerr << "fapx: warning: " << warning << "\n";
    scene.render(frame, job.width, job.height, image);
    if (job.overlay) {
      OverlayInfo overlay;
      overlay.frame = static_cast<size_t>(index);
      overlay.frames = static_cast<size_t>(total);
      overlay.fps = source->fps();
      overlay.has_bits = source->is_fapx();
      overlay.info = info;
      overlay.region_names = regions;
      overlay.paused = true;
      draw_overlay(image, overlay);
    }
    if (!job.quiet && (index % 25 == 0 || index + 1 == last)) {
      std::cerr << "\rfapx render: frame " << index + 1 << " of " << last << std::flush;
    }
  };
  if (y4m) {
    write_file_atomically(job.output, [&](std::ostream& out) {
      Y4mWriter writer(out, job.width, job.height, source->fps());
      for (long index = first; index < last; ++index) {
        draw(index);
        writer.write_frame(image);
      }
    });
  } else if (kind == OutputKind::kOnePng) {
    draw(first);
    make_folder(std::filesystem::path(job.output).parent_path());
    write_png(job.output, image);
  } else if (ends_with(job.output, ".obj")) {  // the deformed mesh (spec/face.md, "OBJ")
    make_folder(std::filesystem::path(job.output).parent_path());
    Mesh mesh;
    for (long index = first; index < last; ++index) {
      source->get(static_cast<size_t>(index), &frame, &info);
      const std::string warning = unidirectional.check(frame, job.input.string());
      if (!warning.empty()) std::cerr << "fapx: warning: " << warning << "\n";
      scene.face().deform(frame, mesh);
      write_face_obj(png_name(job.output, index), scene.face(), mesh, index);
    }
  } else {
    make_folder(kind == OutputKind::kFolder ? std::filesystem::path(job.output)
                                            : std::filesystem::path(job.output).parent_path());
    for (long index = first; index < last; ++index) {
      draw(index);
      write_png(png_name(job.output, index), image);
    }
  }
  if (!job.quiet) std::cerr << "\n";
  return last - first;
}

}  // namespace fapx

// fapx stats IN.fapx [--ref IN.fap [--face FACE]] [--json] [--plot OUT.svg]: where the bits of a
// stream go (per frame, per syntax element, per region) and, against the original track, what they
// cost in fidelity. Owner: codec.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli/verbs.h"
#include "cli/vertex_report.h"
#include "codec/decoder.h"
#include "codec/mpeg4/mpeg4_coder.h"
#include "codec/mpeg4/track_file.h"
#include "codec/stream_report.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/fap_file.h"
#include "core/live_input.h"
#include "core/svg_plot.h"
#include "fapx/version.h"
#include "measure/metrics.h"
#include "net/rtp_sender.h"
#include "patterns/codebook.h"

namespace fapx::cli {

namespace {

constexpr const char* kPsnrDefinition =
    "mean_psnr_db = 10 log10(peak^2 / MSE), MSE over every sample, peak = the largest per-FAP "
    "range (max - min) of the reference; per-FAP PSNR = 10 log10(range^2 / MSE) of that FAP "
    "(errors in FAPU)";

// The vertex error of decoded against reference on face (none: no vertex error).
std::optional<VertexError> vertex_error_of(const std::string& face, const Track& reference,
                                           const Track& decoded) {
  const FaceMeter meter = make_face_meter(face);
  if (!meter) return std::nullopt;
  return meter.meter->measure(reference, decoded);
}

// The vertex error beside the FAPU error: flat keys and the whole report.
void add_vertex_json(nlohmann::json& j, const VertexError& vertex) {
  j["mean_vertex_error_mm"] = vertex.all.mean_mm;
  j["p95_vertex_error_mm"] = vertex.all.p95_mm;
  j["max_vertex_error_mm"] = vertex.all.max_mm;
  j["vertex_error"] = vertex_error_json(vertex);
  j["vertex_error_definition"] = kVertexErrorDefinition;
}

struct StatsArgs {
  std::string input;
  std::string reference;
  std::string face = "default";
  bool json = false;
  std::string plot;
  std::string codebook;
  bool rtp = false;
};

std::string coding_text(const StreamDescription& d) {
  std::string text = d.max_error ? "max_error " + std::to_string(*d.max_error) + " FAPU"
                                 : "fap_quant " + std::to_string(d.fap_quant);
  if (d.region_quant != 0) text += ", regions at fap_quant " + std::to_string(d.region_quant);
  if (d.patterns_only) text += ", patterns only";
  return text;
}

double json_number(double v) { return std::isfinite(v) ? v : -1.0; }

void write_plot(const std::string& path, const std::vector<FrameInfo>& info, const Track* ref,
                const Track& decoded) {
  std::vector<PlotPanel> panels;
  PlotPanel bits{"bits per frame", "frame", "bits", {}};
  PlotSeries series{"bits", {}, {}, false};
  for (std::size_t f = 0; f < info.size(); ++f) {
    series.x.push_back(static_cast<double>(f));
    series.y.push_back(info[f].bits);
  }
  bits.series.push_back(series);
  panels.push_back(bits);
  if (ref && ref->frames.size() == decoded.frames.size()) {
    // The four FAPs of widest range: original against decoded.
    std::vector<std::pair<double, int>> ranges;
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      double lo = 0, hi = 0;
      bool seen = false;
      for (const FapFrame& frame : ref->frames) {
        if (!frame.has(fap)) continue;
        lo = seen ? std::min(lo, frame.get(fap)) : frame.get(fap);
        hi = seen ? std::max(hi, frame.get(fap)) : frame.get(fap);
        seen = true;
      }
      if (seen) ranges.emplace_back(hi - lo, fap);
    }
    std::sort(ranges.rbegin(), ranges.rend());
    for (std::size_t r = 0; r < ranges.size() && r < 4; ++r) {
      const int fap = ranges[r].second;
      PlotPanel panel{"FAP " + std::to_string(fap) + " " + std::string(fap_info(fap).name),
                      "frame",
                      std::string(fapu_name(fap_info(fap).unit)),
                      {}};
      PlotSeries original{"original", {}, {}, false};
      PlotSeries coded{"decoded", {}, {}, false};
      for (std::size_t f = 0; f < ref->frames.size(); ++f) {
        const double x = static_cast<double>(f);
        original.x.push_back(x);
        original.y.push_back(ref->frames[f].has(fap) ? ref->frames[f].get(fap) : NAN);
        coded.x.push_back(x);
        coded.y.push_back(decoded.frames[f].has(fap) ? decoded.frames[f].get(fap) : NAN);
      }
      panel.series = {original, coded};
      panels.push_back(panel);
    }
  }
  const std::string svg = svg_line_plot(panels);
  write_file_atomically(path, [&](std::ostream& out) { out << svg; });
}

// An MPEG-4 FBA stream (.fba): bits per frame, I against P, and the error vs --ref.
void print_fba_stats(const StatsArgs& args, const std::vector<std::uint8_t>& bytes,
                     const std::string& source) {
  std::vector<std::string> warnings;
  mpeg4::Mpeg4Stats stats;
  const Track decoded = mpeg4::decode(bytes, source, &warnings, &stats);
  const auto frames = static_cast<long>(decoded.frames.size());
  std::uint64_t intra_bits = 0, inter_bits = 0;
  std::uint32_t max_bits = 0;
  std::vector<FrameInfo> info(stats.frame_bits.size());
  for (std::size_t f = 0; f < stats.frame_bits.size(); ++f) {
    (stats.frame_intra[f] ? intra_bits : inter_bits) += stats.frame_bits[f];
    max_bits = std::max(max_bits, stats.frame_bits[f]);
    info[f].bits = stats.frame_bits[f];
    info[f].intra = stats.frame_intra[f];
  }
  const long inter_frames = frames - stats.intra_frames;
  const double bits_per_frame =
      frames ? static_cast<double>(stats.stream_bits) / static_cast<double>(frames) : 0.0;
  const double intra_mean =
      stats.intra_frames ? static_cast<double>(intra_bits) / static_cast<double>(stats.intra_frames)
                         : 0.0;
  const double inter_mean =
      inter_frames ? static_cast<double>(inter_bits) / static_cast<double>(inter_frames) : 0.0;
  std::optional<Track> reference;
  std::optional<Distortion> distortion;
  std::optional<VertexError> vertex;
  if (!args.reference.empty()) {
    reference = mpeg4::read_track_file(args.reference).track;
    distortion = measure_distortion(*reference, decoded);
    vertex = vertex_error_of(args.face, *reference, decoded);
  }
  if (args.json) {
    nlohmann::json j;
    j["file"] = args.input;
    j["format"] = "fba";
    j["frames"] = frames;
    j["fps"] = decoded.fps;
    j["bytes"] = bytes.size();
    j["bits_per_frame"] = bits_per_frame;
    j["kbit_per_s"] = bits_per_frame * decoded.fps / 1000.0;
    j["max_frame_bits"] = max_bits;
    j["intra_frames"] = stats.intra_frames;
    j["intra_bits_per_frame"] = intra_mean;
    j["inter_bits_per_frame"] = inter_mean;
    j["frame_bits"] = stats.frame_bits;
    j["warnings"] = warnings;
    if (distortion) {
      j["psnr_definition"] = kPsnrDefinition;
      j["mean_abs_error"] = distortion->mean_abs;
      j["max_abs_error"] = distortion->max_abs;
      j["mean_psnr_db"] = json_number(distortion->mean_psnr_db);
    }
    if (vertex) add_vertex_json(j, *vertex);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s\n", args.input.c_str());
    std::printf("  stream      MPEG-4 FBA (.fba), %ld frames at %g fps\n", frames, decoded.fps);
    std::printf("  size        %zu bytes\n", bytes.size());
    std::printf("  rate        %.2f bits/frame, %.3f kbit/s (max %u bits in one frame)\n",
                bits_per_frame, bits_per_frame * decoded.fps / 1000.0, max_bits);
    std::printf("  frames      intra %.1f bits (%ld frames), inter %.1f bits (%ld frames)\n",
                intra_mean, stats.intra_frames, inter_mean, inter_frames);
    if (distortion) {
      std::printf("  error vs %s: mean %.3f FAPU, max %.3f FAPU, PSNR %.2f dB\n",
                  args.reference.c_str(), distortion->mean_abs, distortion->max_abs,
                  distortion->mean_psnr_db);
      std::printf("  (%s)\n", kPsnrDefinition);
    }
    if (vertex)
      std::printf("%s  (%s)\n", vertex_error_text(*vertex, "  ").c_str(), kVertexErrorDefinition);
    for (const std::string& w : warnings) std::printf("  warning: %s\n", w.c_str());
  }
  if (!args.plot.empty()) write_plot(args.plot, info, reference ? &*reference : nullptr, decoded);
}

}  // namespace

void add_stats_command(CLI::App& app) {
  auto args = std::make_shared<StatsArgs>();
  auto* command = app.add_subcommand("stats",
                                     "Bits per frame of a .fapx stream (per syntax element and "
                                     "region) or a .fba stream; error vs the original");
  command->add_option("input", args->input, ".fapx or .fba file ('-' reads standard input)")
      ->required();
  command->add_option("--ref", args->reference,
                      "the original .fap: error in FAPU, PSNR and vertex error in mm");
  add_face_option(*command, args->face);
  command->add_flag("--json", args->json, "print JSON");
  command->add_option("--plot", args->plot,
                      "write an SVG of bits per frame (and traces with --ref)");
  command->add_option("--codebook", args->codebook, ".fapp codebook the stream names");
  command->add_flag("--rtp", args->rtp,
                    "bits per frame sent over RTP/UDP/IP as `fapx send` sends this stream (its "
                    "packet length; spec/rtp-payload.md)");
  command->callback([args] {
    Codebook loaded;
    if (!args->codebook.empty()) loaded = load_codebook(args->codebook);
    LiveInput input(args->input);
    const std::string source = input.name();
    // The first bytes tell a .fba stream from a .fapx one; a .fba is reported whole.
    std::vector<std::uint8_t> early;
    for (auto bytes = input.read_some(); !bytes.empty(); bytes = input.read_some()) {
      early.insert(early.end(), bytes.begin(), bytes.end());
      if (early.size() >= 8) break;
    }
    if (mpeg4::sniff_track_format(early) == mpeg4::TrackFormat::kFba) {
      for (auto bytes = input.read_some(); !bytes.empty(); bytes = input.read_some())
        early.insert(early.end(), bytes.begin(), bytes.end());
      print_fba_stats(*args, early, source);
      return;
    }
    Track decoded;
    std::vector<FrameInfo> info;
    StreamDecoder decoder(
        source, DecodeOptions{args->codebook.empty() ? nullptr : &loaded, false},
        [&](const FapFrame& frame, long number, std::uint64_t, const FrameInfo& fi) {
          decoded.frames.push_back(frame);
          decoded.frame_numbers.push_back(number);
          info.push_back(fi);
        });
    // Whatever bytes have arrived go to the decoder at once; the report is of the whole.
    // The whole stream is kept only for --rtp, which packetises it.
    std::vector<std::uint8_t> bytes = args->rtp ? early : std::vector<std::uint8_t>{};
    decoder.feed(early);
    for (auto chunk = input.read_some(); !chunk.empty(); chunk = input.read_some()) {
      decoder.feed(chunk);
      if (args->rtp) bytes.insert(bytes.end(), chunk.begin(), chunk.end());
    }
    decoder.finish();
    const StreamDescription& d = decoder.description();
    decoded.fps = d.track.fps;
    const StreamReport report =
        make_stream_report(info, decoder.stats(), d.track.fps, input.bytes_read());

    std::optional<Track> reference;
    std::optional<Distortion> distortion;
    std::optional<VertexError> vertex;
    if (!args->reference.empty()) {
      reference = mpeg4::read_track_file(args->reference).track;
      distortion = measure_distortion(*reference, decoded);
      vertex = vertex_error_of(args->face, *reference, decoded);
    }

    if (args->json) {
      nlohmann::json j;
      j["file"] = args->input;
      j["version"] = std::to_string(d.version_major) + "." + std::to_string(d.version_minor);
      j["name"] = d.track.name;
      j["coding"] = coding_text(d);
      j["codebook_hash"] = fapx::api::hex(d.codebook_hash);
      j["codebook_embedded"] = d.codebook_embedded;
      j["intra_period"] = d.intra_period;
      j["frames"] = report.frames;
      j["fps"] = report.fps;
      j["bytes"] = report.stream_bytes;
      j["header_bits"] = report.header_bits;
      j["bits_per_frame"] = report.bits_per_frame;
      j["kbit_per_s"] = report.kbit_per_s;
      j["max_frame_bits"] = report.max_frame_bits;
      j["intra_bits_per_frame"] = report.intra_bits_per_frame;
      j["inter_bits_per_frame"] = report.inter_bits_per_frame;
      for (const auto& [name, bits] : report.element_bits_per_frame)
        j["element_bits_per_frame"][name] = bits;
      for (const auto& [name, bits] : report.region_bits_per_frame)
        j["region_bits_per_frame"][name] = bits;
      j["frame_bits"] = nlohmann::json::array();
      for (const FrameInfo& fi : info) j["frame_bits"].push_back(fi.bits);
      j["warnings"] = decoder.warnings();
      if (args->rtp) {
        const net::WireCost cost = net::wire_cost(bytes, net::PacketiserOptions{});
        j["rtp"] = {{"packets", cost.rtp_packets},
                    {"in_band_bits_per_frame", cost.bits_per_frame(cost.stream_bytes)},
                    {"rtp_bits_per_frame", cost.bits_per_frame(cost.rtp_bytes())},
                    {"ipv4_bits_per_frame", cost.bits_per_frame(cost.wire_bytes(false))},
                    {"ipv6_bits_per_frame", cost.bits_per_frame(cost.wire_bytes(true))}};
      }
      if (distortion) {
        j["psnr_definition"] = kPsnrDefinition;
        j["mean_abs_error"] = distortion->mean_abs;
        j["max_abs_error"] = distortion->max_abs;
        j["mean_psnr_db"] = json_number(distortion->mean_psnr_db);
        for (const FapDistortion& f : distortion->per_fap) {
          j["per_fap"].push_back({{"fap", f.fap},
                                  {"mean_abs", f.mean_abs},
                                  {"max_abs", f.max_abs},
                                  {"psnr_db", json_number(f.psnr_db)}});
        }
      }
      if (vertex) add_vertex_json(j, *vertex);
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("%s\n", args->input.c_str());
      std::printf("  stream      .fapx %d.%d, %s, intra every %d frames, codebook %s%s\n",
                  d.version_major, d.version_minor, coding_text(d).c_str(), d.intra_period,
                  fapx::api::hex(d.codebook_hash).c_str(),
                  d.codebook_embedded ? " (embedded)" : "");
      std::printf("  track       %s, %ld frames at %g fps\n", d.track.name.c_str(), report.frames,
                  report.fps);
      std::printf("  size        %llu bytes (header %llu bits)\n",
                  static_cast<unsigned long long>(report.stream_bytes),
                  static_cast<unsigned long long>(report.header_bits));
      std::printf("  rate        %.2f bits/frame, %.3f kbit/s (max %u bits in one frame)\n",
                  report.bits_per_frame, report.kbit_per_s, report.max_frame_bits);
      std::printf(
          "  frames      intra %.1f bits (%ld frames, packet overhead on them), inter %.1f bits\n",
          report.intra_bits_per_frame, report.intra_frames, report.inter_bits_per_frame);
      std::printf("  bits/frame by syntax element\n");
      for (const auto& [name, bits] : report.element_bits_per_frame)
        std::printf("    %-16s %8.2f\n", name.c_str(), bits);
      std::printf("  bits/frame by region\n");
      for (std::size_t k = 0; k < report.region_bits_per_frame.size(); ++k) {
        const auto& [name, bits] = report.region_bits_per_frame[k];
        std::string use;
        if (k < report.pattern_use.size()) {
          for (std::size_t p = 0; p < report.pattern_use[k].size(); ++p)
            use += (p ? " " : "  patterns used: ") + std::to_string(report.pattern_use[k][p]);
        }
        std::printf("    %-16s %8.2f%s\n", name.c_str(), bits, use.c_str());
      }
      if (distortion) {
        std::printf("  error vs %s: mean %.3f FAPU, max %.3f FAPU, PSNR %.2f dB\n",
                    args->reference.c_str(), distortion->mean_abs, distortion->max_abs,
                    distortion->mean_psnr_db);
        std::printf("  (%s)\n", kPsnrDefinition);
        std::printf("    %-4s %-24s %-6s %9s %9s %9s\n", "FAP", "name", "unit", "mean", "max",
                    "PSNR dB");
        for (const FapDistortion& f : distortion->per_fap) {
          const FapInfo& fi = fap_info(f.fap);
          std::printf("    %-4d %-24s %-6s %9.3f %9.3f %9.2f\n", f.fap, fi.name.data(),
                      fapu_name(fi.unit).data(), f.mean_abs, f.max_abs, f.psnr_db);
        }
      }
      if (vertex) {
        std::printf("%s  (%s)\n", vertex_error_text(*vertex, "  ").c_str(), kVertexErrorDefinition);
      }
      if (args->rtp)
        std::printf("  rtp         %s\n",
                    net::wire_cost(bytes, net::PacketiserOptions{}).summary(bytes.size()).c_str());
      for (const std::string& w : decoder.warnings()) std::printf("  warning: %s\n", w.c_str());
    }
    if (!args->plot.empty())
      write_plot(args->plot, info, reference ? &*reference : nullptr, decoded);
  });
}

}  // namespace fapx::cli

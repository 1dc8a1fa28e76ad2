// fapx encode IN.fap -o OUT.fapx: a .fap track into a .fapx stream (or, with --codec mpeg4,
// into our reconstruction of the standard's predictive FAP stream). Owner: codec.
// Streaming: frames are read one at a time and each packet is written (and flushed) as soon
// as its last frame has arrived, so `... | fapx encode - -o - | ...` works live.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/verbs.h"
#include "codec/codec.h"
#include "codec/encoder.h"
#include "codec/mpeg4/mpeg4_coder.h"
#include "codec/mpeg4/track_file.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/fap_file.h"
#include "core/live_input.h"
#include "patterns/codebook.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"

namespace fapx::cli {

namespace {

struct EncodeArgs {
  std::string input;
  std::string output;
  int quant = 1;
  std::optional<double> max_error;
  bool patterns_only = false;
  std::optional<double> lambda;
  std::optional<int> packet_beam;
  double max_visual_error = kDefaultMaxVisualError;
  int region_quant = 0;
  std::string face = "default";
  std::string codebook;
  bool embed_codebook = false;
  int intra = 0;
  int header_every = kDefaultHeaderEvery;
  std::string packet;  // frames, or milliseconds with "ms"
  std::string codec = "fapx";
  std::string start_codes = "off";
  std::string rounding = "nearest";
};

// --packet: "N" frames or "Nms" (rounded to whole frames at fps, at least one).
int packet_frames_of(const std::string& text, double fps) {
  const bool ms = text.size() > 2 && text.ends_with("ms");
  const std::string number = ms ? text.substr(0, text.size() - 2) : text;
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != number.size() || !(value > 0) || value > 1e7)
    throw Error("encode: --packet " + text +
                ": frames (e.g. 5) or milliseconds (e.g. 200ms) expected");
  const double frames = ms ? value * fps / 1000.0 : value;
  return std::max(1, static_cast<int>(std::lround(frames)));
}

void encode_mpeg4(const EncodeArgs& args) {
  if (!args.packet.empty()) throw Error("encode: --packet applies to --codec fapx only");
  if (args.max_error || args.patterns_only || args.lambda || args.packet_beam ||
      !args.codebook.empty() || args.embed_codebook)
    throw Error(
        "encode: --max-error, --patterns-only, --lambda, --packet-beam, --codebook and "
        "--embed-codebook apply to --codec fapx only");
  const FapReadResult read = mpeg4::read_track_file(args.input);
  for (const std::string& w : read.warnings) std::cerr << "fapx: warning: " << w << "\n";
  mpeg4::Mpeg4Options options;
  options.fap_quant = args.quant;
  options.intra_period = args.intra;
  using S = mpeg4::Mpeg4Options::StartCodes;
  options.start_codes = args.start_codes == "intra" ? S::kIntra
                        : args.start_codes == "all" ? S::kEveryFrame
                                                    : S::kNone;
  options.rounding = args.rounding == "reference" ? mpeg4::Mpeg4Options::Rounding::kReference
                                                  : mpeg4::Mpeg4Options::Rounding::kNearest;
  const auto bytes = mpeg4::encode(read.track, options);
  write_bytes_atomically(args.output, bytes);
}

void encode_fapx(const EncodeArgs& args) {
  if (args.start_codes != "off" || args.rounding != "nearest")
    throw Error("encode: --start-codes and --rounding apply to --codec mpeg4 only");
  Codebook loaded;
  if (!args.codebook.empty()) loaded = load_codebook(args.codebook);
  const Codebook& codebook = args.codebook.empty() ? default_codebook() : loaded;
  EncodeOptions options;
  options.quant = args.quant;
  options.max_error = args.max_error;
  options.patterns_only = args.patterns_only;
  if (args.lambda) options.patterns_only_lambda = *args.lambda;
  if (args.packet_beam) options.packet_search_beam = *args.packet_beam;
  // Patterns-only streams keep every region within the visual bound on the face.
  options.max_visual_error = args.max_visual_error;
  options.region_quant = args.region_quant;
  if (args.patterns_only && args.max_visual_error > 0) {
    const auto face = make_face(args.face);
    options.visual_model =
        std::make_shared<const VisualModel>(build_visual_model(*face, args.face));
  }
  options.intra_period = args.intra;
  options.embed_codebook = args.embed_codebook;
  options.header_every = args.header_every;

  // Whatever bytes have arrived: a frame is encoded as soon as its value line is in.
  LiveInput input(args.input);
  LiveInputBuffer buffer(input);
  std::istream in(&buffer);
  FapReader reader(in, input.name());
  const FapHeader& h = reader.header();
  if (!args.packet.empty()) options.packet_frames = packet_frames_of(args.packet, h.fps);
  // The encoder's errors are about the codebook, or about the frame just read: say which.
  const std::string codebook_name = args.codebook.empty() ? "the default codebook" : args.codebook;
  auto encoder_made = [&] {
    try {
      return std::make_unique<StreamEncoder>(TrackInfo{h.version, h.name, h.fps}, codebook,
                                             options);
    } catch (const Error& e) {
      if (!std::string_view(e.what()).starts_with("codebook")) throw;
      throw Error(codebook_name + ": " + e.what());
    }
  };
  const std::unique_ptr<StreamEncoder> made = encoder_made();
  StreamEncoder& encoder = *made;
  long frames = 0;
  std::uint64_t bytes_written = 0;
  write_file_atomically(args.output, [&](std::ostream& out) {
    std::vector<std::uint8_t> ready;
    auto drain = [&] {
      if (ready.empty()) return;
      out.write(reinterpret_cast<const char*>(ready.data()),
                static_cast<std::streamsize>(ready.size()));
      out.flush();  // a live consumer gets each packet now
      bytes_written += ready.size();
      ready.clear();
    };
    long number = 0;
    while (auto frame = reader.next(&number)) {
      try {
        encoder.push(*frame, number, ready);
      } catch (const Error& e) {
        throw Error(location(input.name(), reader.line()) + ": " + e.what());
      }
      ++frames;
      drain();
    }
    encoder.finish(ready);
    drain();
  });
  for (const std::string& w : reader.warnings()) std::cerr << "fapx: warning: " << w << "\n";
  if (args.output != "-" && frames > 0) {
    const double bits_per_frame = 8.0 * static_cast<double>(bytes_written) / frames;
    std::fprintf(stderr, "%s: %ld frames, %llu bytes, %.1f bits/frame, %.2f kbit/s\n",
                 args.output.c_str(), frames, static_cast<unsigned long long>(bytes_written),
                 bits_per_frame, bits_per_frame * h.fps / 1000.0);
  }
}

}  // namespace

void add_encode_command(CLI::App& app) {
  auto args = std::make_shared<EncodeArgs>();
  auto* command = app.add_subcommand("encode", "Encode a .fap track into a .fapx stream");
  command->add_option("input", args->input, ".fap file ('-' reads standard input)")->required();
  command->add_option("-o,--output", args->output, ".fapx file ('-' writes standard output)")
      ->required();
  auto* quant =
      command
          ->add_option(
              "--quant", args->quant,
              "0..31: every low-level FAP within QP[fap] x Q / 2 of the input (0: lossless for "
              "integer values)")
          ->check(CLI::Range(0, 31));
  command->add_option("--max-error", args->max_error, "one error bound in FAPU for every FAP")
      ->excludes(quant);
  auto* patterns_only =
      command->add_flag("--patterns-only", args->patterns_only,
                        "drop the residual layer: pattern index and representative value only "
                        "(lossy, the lowest rate; FAPs of no region keep the bound)");
  command
      ->add_option("--lambda", args->lambda,
                   "with --patterns-only: bits one FAPU of absolute error is worth (default "
                   "1/40 = 0.025); smaller: fewer bits, more error")
      ->check(CLI::Range(0.0, 1000.0))
      ->needs(patterns_only);
  command
      ->add_option("--packet-beam", args->packet_beam,
                   "with --patterns-only: paths kept per region when choosing over each "
                   "packet's frames (default 8; 0: frame by frame, faster, more bits)")
      ->check(CLI::Range(0, 64))
      ->needs(patterns_only);
  command
      ->add_option("--max-visual-error", args->max_visual_error,
                   "with --patterns-only: the largest error of a region on the face, mm at its "
                   "worst vertex (default 1; 0: none); a region beyond it gets a residual")
      ->check(CLI::Range(0.0, 1e6))
      ->needs(patterns_only);
  command
      ->add_option("--region-quant", args->region_quant,
                   "with --patterns-only and the visual bound: the quantiser of the regions' "
                   "FAPs, 1..31 (default 0: chosen from the bound, 11 at 1 mm on the default "
                   "face); head rotation and the other FAPs of no region keep --quant")
      ->check(CLI::Range(0, 31))
      ->needs(patterns_only);
  command
      ->add_option("--face", args->face,
                   "with --patterns-only: the face --max-visual-error measures on (default, or a "
                   "CANDIDE-3 .wfm file)")
      ->needs(patterns_only);
  command->add_option("--codebook", args->codebook, ".fapp codebook (default: the built-in one)");
  command->add_flag("--embed-codebook", args->embed_codebook,
                    "put the codebook in the stream (else the stream names it by hash)");
  command->add_option("--intra", args->intra, "frames per packet (intra period); 0: one second")
      ->check(CLI::Range(0, 65535));
  command
      ->add_option("--header-every", args->header_every,
                   "a copy of the stream header every K intra periods, for decoders that join "
                   "or meet a damaged header; 0: the header once")
      ->check(CLI::Range(0, 65535));
  command->add_option("--packet", args->packet,
                      "low delay: frames per packet (N) or milliseconds (Nms), up to the intra "
                      "period; packets between intra ones continue the one before (.fapx 2.1)");
  command
      ->add_option("--codec", args->codec,
                   "fapx (default) or mpeg4 (a standard MPEG-4 FBA stream, .fba, as the FBA "
                   "reference decoder reads it)")
      ->check(CLI::IsMember({"fapx", "mpeg4"}));
  command
      ->add_option("--start-codes", args->start_codes,
                   "mpeg4: fba_object_plane_start_code before no frame (off, default, as the "
                   "reference encoder), each I frame (intra) or every frame (all)")
      ->check(CLI::IsMember({"off", "intra", "all"}));
  command
      ->add_option("--rounding", args->rounding,
                   "mpeg4: nearest (default: half away from 0) or reference (as the reference "
                   "encoder: half a step to 0, P frames quantise the difference)")
      ->check(CLI::IsMember({"nearest", "reference"}));
  command->callback([args] {
    if (args->codec == "mpeg4") {
      encode_mpeg4(*args);
    } else {
      encode_fapx(*args);
    }
  });
}

}  // namespace fapx::cli

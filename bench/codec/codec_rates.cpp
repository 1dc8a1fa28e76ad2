// codec_rates [DATA_DIR]: bits per frame of fapx against the mpeg4 baseline on every real
// .fap track (default ../shared/data/fap beside the project), at Q = 1, 2, 4, 8, 16, and of
// fapx --patterns-only with its error. The quick measurement behind the README's rate
// table (fapx compare gives the full rate/distortion table).
#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/frame_syntax.h"
#include "codec/model_priors.h"
#include "codec/mpeg4/mpeg4_coder.h"
#include "codec/stream_format.h"
#include "core/error.h"
#include "core/fap_file.h"
#include "measure/metrics.h"
#include "patterns/codebook.h"
#include "patterns/learn.h"

namespace {

// --train-priors: how often each binary decision of the integer models came out 0 and 1,
// per prior family (codec/model_priors.h), pooled over FAPs, FAP groups and regions.
struct PriorCounts {
  // [family][node]: node 0 nonzero, 1 negative, 2..17 more[k], 18..33 mantissa_top[k]
  std::array<std::array<std::array<double, 2>, 34>, fapx::codec::kPriorFamilies> n{};
  std::array<std::array<double, 2>, fapx::codec::kBitPriorFamilies> bits{};
};

struct CountingSide {
  fapx::codec::RangeDecoder* rc;  // a pointer: code_frame() copies its Side
  const fapx::codec::CodingParams* params;
  fapx::codec::Models* models;
  PriorCounts* counts;
  bool bad = false;
  void bit(fapx::codec::BitModel& model, int& bit) {
    bit = rc->decode(model);
    const int family = bit_family_of(model);
    if (family >= 0) counts->bits[static_cast<std::size_t>(family)][bit] += 1;
  }
  void data_bit(fapx::codec::BitModel& model, int& value) { bit(model, value); }
  int bit_family_of(const fapx::codec::BitModel& model) const {
    using namespace fapx::codec;
    if (&model == &models->mask_as_header) return kBitPriorMaskAsHeader;
    if (&model == &models->mask_same) return kBitPriorMaskSame;
    if (&model == &models->frame_number_next) return kBitPriorFrameNumberNext;
    for (const RegionModels& region : models->region) {
      for (std::size_t i = 0; i < 4; ++i) {
        if (&model == &region.mode_coded[i]) return kBitPriorModeCoded + static_cast<int>(i);
        if (&model == &region.mode_temporal[i]) return kBitPriorModeTemporal + static_cast<int>(i);
      }
    }
    return -1;
  }
  template <class Array>
  static bool inside(const fapx::codec::IntModel& model, const Array& array, std::size_t& index) {
    const auto* first = reinterpret_cast<const fapx::codec::IntModel*>(&array);
    const std::size_t size = sizeof(Array) / sizeof(fapx::codec::IntModel);
    if (&model < first || &model >= first + size) return false;
    index = static_cast<std::size_t>(&model - first);
    return true;
  }
  int family_of(const fapx::codec::IntModel& model) const {
    using namespace fapx::codec;
    std::size_t i = 0;
    if (inside(model, models->residual, i))
      return kPriorResidual + static_cast<int>(i % (2 * kPlainContexts));
    if (inside(model, models->plain_delta, i))
      return kPriorPlainDelta + static_cast<int>(i % kPlainContexts);
    if (inside(model, models->plain_intra, i)) return kPriorPlainIntra;
    for (const RegionModels& region : models->region)
      if (&model == &region.rep_delta)
        return params->patterns_only ? kPriorRepDeltaPatternsOnly : kPriorRepDelta;
    return -1;
  }
  void integer(fapx::codec::IntModel& model, std::int64_t& value) {
    value = fapx::codec::decode_int(*rc, model);
    const int family = family_of(model);
    if (family < 0) return;
    auto& n = counts->n[static_cast<std::size_t>(family)];
    n[0][value != 0] += 1;
    if (value == 0) return;
    n[1][value < 0] += 1;
    const std::uint64_t magnitude = static_cast<std::uint64_t>(value < 0 ? -value : value);
    const int k = fapx::codec::magnitude_class(magnitude);
    for (int j = 0; j <= k && j < fapx::codec::kClassContexts; ++j)
      n[static_cast<std::size_t>(2 + j)][j < k] += 1;
    if (k > 0 && k < fapx::codec::kClassContexts)
      n[static_cast<std::size_t>(18 + k)][(magnitude >> (k - 1)) & 1] += 1;
  }
  void small(fapx::codec::IntModel& model, int& value) {
    value = static_cast<int>(fapx::codec::decode_int(*rc, model));
  }
  std::uint64_t tell() const { return rc->tell_q8(); }
};

void count_decisions(const std::vector<std::uint8_t>& bytes, const fapx::Codebook& codebook,
                     PriorCounts& counts) {
  using namespace fapx::codec;
  const auto header = parse_stream_header(bytes);
  if (header.status != ParseStatus::kOk) return;
  const StreamHeader& h = header.header;
  const CodingParams params =
      make_coding_params(codebook, h.quant_mode, h.fap_quant, h.max_error, h.patterns_only(),
                         h.fap_mask, "train", h.region_quant);
  CodingState state;
  FrameSyntax syntax;
  syntax.region.resize(params.regions.size());
  ElementTally tally;
  tally.region.assign(params.regions.size() + 1, 0);
  std::array<std::int64_t, fapx::kFapCount> level{}, motion{};
  std::size_t pos = header.size;
  while (pos < bytes.size()) {
    const auto copy = parse_stream_header(std::span<const std::uint8_t>(bytes).subspan(pos));
    if (copy.status == ParseStatus::kOk) {  // a copy of the header (spec 9.2)
      pos += copy.size;
      continue;
    }
    const auto packet =
        parse_packet(std::span<const std::uint8_t>(bytes).subspan(pos), h.intra_period);
    if (packet.status != ParseStatus::kOk) return;
    state.reset(params);
    state.packet_first_frame = static_cast<std::int64_t>(packet.packet.first_frame);
    RangeDecoder rc(packet.packet.payload.data(),
                    packet.packet.payload.data() + packet.packet.payload.size());
    CountingSide side{&rc, &params, &state.models, &counts};
    for (std::uint32_t f = 0; f < packet.packet.frame_count; ++f) {
      code_frame(side, params, state, syntax, tally);
      if (!reconstruct_levels(params, state, syntax, level, motion)) return;
      advance_state(params, state, syntax, level, motion);
    }
    pos += packet.packet.size;
  }
}

// Prints codec/model_priors.h from the counts.
void print_priors(const PriorCounts& counts, const std::string& provenance) {
  std::printf(
      "// Initial probabilities of the integer models (spec/bitstream.md 6.2), generated by\n"
      "// `build/bench/codec/codec_rates --train-priors` from %s.\n"
      "// [family][nonzero, negative, more[0..15], mantissa_top[0..15]]: P(bit == 0) in\n"
      "// 1/65536. Part of the bitstream: changing one changes every stream.\n"
      "#pragma once\n\n#include <array>\n#include <cstdint>\n\nnamespace fapx::codec {\n\n"
      "// Families: residual[mode][c] (mode x 3 + c), plain_delta[c], plain_intra, rep_delta\n"
      "// (bounded modes), rep_delta (patterns only).\n"
      "inline constexpr int kPriorResidual = 0;\n"
      "inline constexpr int kPriorPlainDelta = 6;\n"
      "inline constexpr int kPriorPlainIntra = 9;\n"
      "inline constexpr int kPriorRepDelta = 10;\n"
      "inline constexpr int kPriorRepDeltaPatternsOnly = 11;\n"
      "inline constexpr int kPriorFamilies = 12;\n\n"
      "inline constexpr std::array<std::array<std::uint16_t, 34>, kPriorFamilies> kIntPriorP0 = "
      "{{\n",
      provenance.c_str());
  for (const auto& family : counts.n) {
    std::printf("    {");
    for (std::size_t node = 0; node < family.size(); ++node) {
      const double p = (family[node][0] + 1.0) / (family[node][0] + family[node][1] + 2.0);
      const long v = std::lround(std::clamp(p * 65536.0, 1024.0, 64512.0));
      std::printf("%s%ld", node ? ", " : "", v);
    }
    std::printf("},\n");
  }
  std::printf(
      "}};\n\n"
      "// Binary models: mode_coded[0..3], mode_temporal[0..3] (every region), mask_as_header,\n"
      "// mask_same, frame_number_next.\n"
      "inline constexpr int kBitPriorModeCoded = 0;\n"
      "inline constexpr int kBitPriorModeTemporal = 4;\n"
      "inline constexpr int kBitPriorMaskAsHeader = 8;\n"
      "inline constexpr int kBitPriorMaskSame = 9;\n"
      "inline constexpr int kBitPriorFrameNumberNext = 10;\n"
      "inline constexpr int kBitPriorFamilies = 11;\n\n"
      "inline constexpr std::array<std::uint16_t, kBitPriorFamilies> kBitPriorP0 = {");
  for (std::size_t f = 0; f < counts.bits.size(); ++f) {
    const double p = (counts.bits[f][0] + 1.0) / (counts.bits[f][0] + counts.bits[f][1] + 2.0);
    std::printf("%s%ld", f ? ", " : "", std::lround(std::clamp(p * 65536.0, 1024.0, 64512.0)));
  }
  std::printf("};\n\n}  // namespace fapx::codec\n");
}

// The tracks the default codebook holds out (scripts/learn_default_codebook.sh).
bool held_out(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  return name == "hate.fap" || name == "joy.fap" || name == "S100_surp.fap" ||
         name == "S102_sad.fap";
}

}  // namespace

// Usage: codec_rates [--learn] [--codebook F.fapp] [DATA_DIR]. --learn: a codebook learned
// from the measured tracks themselves (in-sample: an upper bound on what patterns give).
int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  bool learn = false;
  bool train_priors = false;
  std::string codebook_file;
  std::string save_file;
  fs::path dir = fs::path(FAPX_SOURCE_DIR) / ".." / "shared" / "data" / "fap";
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--learn") {
      learn = true;
    } else if (arg == "--train-priors") {
      train_priors = true;
    } else if (arg == "--save-codebook" && a + 1 < argc) {
      save_file = argv[++a];
    } else if (arg == "--codebook" && a + 1 < argc) {
      codebook_file = argv[++a];
    } else {
      dir = arg;
    }
  }
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    std::printf("codec_rates: %s not found: nothing measured\n", dir.string().c_str());
    return 0;
  }
  const std::vector<fs::path> files = fapx::find_fap_files(std::array{dir.string()});
  fapx::Codebook chosen = fapx::default_codebook();
  if (!codebook_file.empty()) chosen = fapx::load_codebook(codebook_file);
  if (learn) {
    std::vector<fapx::Track> corpus;
    for (const auto& file : files) corpus.push_back(fapx::read_fap_file(file).track);
    chosen = fapx::learn_codebook(corpus, fapx::LearnOptions{}).codebook;
    std::printf("codebook learned from the %zu tracks measured (in-sample)\n", corpus.size());
  }
  if (!save_file.empty()) fapx::save_codebook(save_file, chosen);
  const fapx::Codebook& codebook = chosen;
  if (train_priors) {
    PriorCounts counts;
    int trained = 0;
    for (const auto& file : files) {
      if (held_out(file)) continue;
      const fapx::Track track = fapx::read_fap_file(file).track;
      if (track.frames.size() < 2) continue;
      ++trained;
      for (int q : {1, 2, 4, 8, 16}) {
        for (bool patterns_only : {false, true}) {
          fapx::EncodeOptions options;
          options.quant = q;
          options.patterns_only = patterns_only;
          count_decisions(fapx::encode_track(track, codebook, options), codebook, counts);
        }
      }
    }
    print_priors(counts, "the " + std::to_string(trained) +
                             " real tracks of more than one frame that the default codebook "
                             "trains on, at Q = 1, 2, 4, 8, 16, with and without --patterns-only");
    return 0;
  }
  const std::vector<int> quants = {1, 2, 4, 8, 16};
  std::map<int, std::vector<double>> ratios;  // fapx bits / mpeg4 bits per track
  std::map<int, double> fapx_sum, mpeg4_sum;
  const std::array<int, 2> kIntraChoices = {0, 125};  // 0: the default, 1 s
  std::array<double, 2> po_bits{}, po_err{};
  int po_tracks = 0, tracks = 0;
  std::printf("%-34s %6s %4s %3s %9s %9s %6s\n", "track", "frames", "fps", "Q", "fapx b/f",
              "mpeg4 b/f", "ratio");
  for (const auto& file : files) {
    const fapx::Track track = fapx::read_fap_file(file).track;
    if (track.frames.size() < 2) continue;  // single poses: no rate to speak of
    ++tracks;
    const double n = static_cast<double>(track.frames.size());
    for (int q : quants) {
      fapx::EncodeOptions options;
      options.quant = q;
      const double fapx_bpf =
          8.0 * static_cast<double>(fapx::encode_track(track, codebook, options).size()) / n;
      fapx::mpeg4::Mpeg4Options m;
      m.fap_quant = q;
      double mpeg4_bpf = 0;
      try {
        mpeg4_bpf = 8.0 * static_cast<double>(fapx::mpeg4::encode(track, m).size()) / n;
      } catch (const fapx::Error& e) {
        std::printf("%-34s mpeg4 failed: %s\n", file.filename().string().c_str(), e.what());
        continue;
      }
      ratios[q].push_back(fapx_bpf / mpeg4_bpf);
      fapx_sum[q] += fapx_bpf;
      mpeg4_sum[q] += mpeg4_bpf;
      std::printf("%-34s %6zu %4g %3d %9.1f %9.1f %6.3f\n", file.filename().string().c_str(),
                  track.frames.size(), track.fps, q, fapx_bpf, mpeg4_bpf, fapx_bpf / mpeg4_bpf);
    }
    if (track.fps == 25) {
      // The default one intra packet per second, and one per 5 s (fewer join points: the
      // intra frames and packet framing weigh less on the patterns-only rate).
      for (std::size_t v = 0; v < kIntraChoices.size(); ++v) {
        fapx::EncodeOptions po;
        po.patterns_only = true;
        po.intra_period = kIntraChoices[v];
        const auto bytes = fapx::encode_track(track, codebook, po);
        const auto decoded = fapx::decode_stream(bytes, file.string(), &codebook);
        const auto d = fapx::measure_distortion(track, decoded.track);
        const double bpf = 8.0 * static_cast<double>(bytes.size()) / n;
        std::printf(
            "%-34s %6zu %4g  patterns-only --intra %-3d %6.1f bits/frame, mean error %.2f FAPU, "
            "max %.1f\n",
            file.filename().string().c_str(), track.frames.size(), track.fps,
            v == 0 ? 25 : kIntraChoices[v], bpf, d.mean_abs, d.max_abs);
        po_bits[v] += bpf;
        po_err[v] += d.mean_abs;
      }
      ++po_tracks;
    }
  }
  std::printf("\nover %d tracks (more than one frame), codebook %016llx\n", tracks,
              static_cast<unsigned long long>(fapx::codebook_hash(codebook)));
  for (int q : quants) {
    double mean_ratio = 0;
    for (double r : ratios[q]) mean_ratio += r;
    mean_ratio /= std::max<std::size_t>(1, ratios[q].size());
    std::printf(
        "Q=%-2d fapx %7.1f b/f  mpeg4 %7.1f b/f  mean per-track ratio %.3f  ratio of means %.3f\n",
        q, fapx_sum[q] / ratios[q].size(), mpeg4_sum[q] / ratios[q].size(), mean_ratio,
        fapx_sum[q] / mpeg4_sum[q]);
  }
  for (std::size_t v = 0; po_tracks && v < kIntraChoices.size(); ++v)
    std::printf(
        "patterns-only on the %d tracks at 25 fps, intra every %s: %.1f bits/frame, mean error "
        "%.2f FAPU\n",
        po_tracks, v == 0 ? "1 s" : "5 s", po_bits[v] / po_tracks, po_err[v] / po_tracks);
  return 0;
}

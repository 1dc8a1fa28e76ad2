// visual_rates [DATA_DIR] [--openface DIR] [--bound MM] [--lambda L] [--quant Q]: patterns-only
// with its visual bound (codec/visual_bound.h) on every real track of more than one frame
// (default ../shared/data/fap beside the project, and the OpenFace CSVs of
// ../shared/data/openface as `fapx import` makes them with Greta's AU library
// ../shared/data/greta/aulibrary.xml and its other defaults), beside fapx at Q = 4 and 16, the
// MPEG-4 coder at Q = 4 and 16 and patterns-only without the bound: bits/frame and the vertex error
// on the default face (measure/face_error.h: the face deformed with the input and with the decoded
// frames; mean, 95th percentile and worst, mm, as decoded). The last columns say whether
// patterns-only at its default meets issue 20: fewer bits than Q16, a worst no larger than
// Q16's, a mean below Q4's.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "codec/codec.h"
#include "core/error.h"
#include "core/fap_file.h"
#include "measure/compare.h"
#include "measure/face_error.h"
#include "measure/metrics.h"
#include "patterns/import/import.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"

namespace {

using namespace fapx;

// Bits by syntax element over every track a coder ran on, and frames.
struct ElementBits {
  std::array<double, kSyntaxElementCount> bits{};
  long frames = 0;
};

Coder patterns_only_coder(const std::string& setting, std::shared_ptr<const VisualModel> model,
                          double bound, double lambda, int quant, int region_quant,
                          std::shared_ptr<ElementBits> elements) {
  return {
      "fapx patterns-only", 1,
      [model, bound, lambda, quant, region_quant, elements](
          const Track& track, std::span<const std::uint8_t>, const std::filesystem::path& path) {
        EncodeOptions options;
        options.patterns_only = true;
        options.visual_model = model;
        options.max_visual_error = bound;
        options.patterns_only_lambda = lambda;
        options.quant = quant;
        if (model) options.region_quant = region_quant;
        const auto bytes = encode_track(track, default_codebook(), options);
        DecodedStream decoded = decode_stream(bytes, path.string() + " (fapx)");
        if (!decoded.warnings.empty())
          throw Error("fapx decoder warned: " + decoded.warnings.front());
        for (std::size_t e = 0; e < kSyntaxElementCount; ++e)
          elements->bits[e] += decoded.stats.element_bits[e];
        elements->frames += static_cast<long>(track.frames.size());
        return CoderResult{bytes.size() * 8, std::move(decoded.track)};
      },
      setting};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string data = std::string(FAPX_SOURCE_DIR) + "/../shared/data/fap";
    std::string openface = std::string(FAPX_SOURCE_DIR) + "/../shared/data/openface";
    double bound = kDefaultMaxVisualError;
    double lambda = kDefaultPatternsOnlyLambda;
    int quant = 1;
    bool frontier = false;
    int region_quant = 0;
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg == "--bound" && a + 1 < argc) {
        bound = std::atof(argv[++a]);
      } else if (arg == "--openface" && a + 1 < argc) {
        openface = argv[++a];
      } else if (arg == "--quant" && a + 1 < argc) {
        quant = std::atoi(argv[++a]);
      } else if (arg == "--lambda" && a + 1 < argc) {
        lambda = std::atof(argv[++a]);
      } else if (arg == "--region-quant" && a + 1 < argc) {
        region_quant = std::atoi(argv[++a]);
      } else if (arg == "--frontier") {
        frontier = true;
      } else if (arg.starts_with("-")) {
        std::fprintf(stderr,
                     "usage: visual_rates [DATA_DIR] [--openface DIR] [--bound MM] [--lambda L] "
                     "[--quant Q] [--region-quant Q] [--frontier]\n");
        return 2;
      } else {
        data = arg;
      }
    }
    if (!std::filesystem::is_directory(data)) {
      std::printf("visual_rates: %s not found: nothing measured\n", data.c_str());
      return 0;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& file : find_fap_files(std::vector<std::string>{data}))
      if (read_fap_file(file).track.frames.size() > 1) files.push_back(file);
    const std::size_t fap_tracks = files.size();
    // The OpenFace tracks, imported as `fapx import` does, written as .fap files to a
    // temporary folder (the comparison reads files: the MPEG-4 coder codes their text).
    const std::filesystem::path au_library =
        std::filesystem::path(openface) / ".." / "greta" / "aulibrary.xml";
    const std::filesystem::path imported =
        std::filesystem::temp_directory_path() /
        ("visual_rates-" + std::to_string(static_cast<long>(::getpid())));
    if (std::filesystem::is_directory(openface) && std::filesystem::is_regular_file(au_library)) {
      import::ImportOptions import_options;
      import_options.au_library = au_library;
      const import::ImportResult result = import::import_inputs({openface}, import_options);
      std::filesystem::remove_all(imported);
      import::write_tracks(result, imported);
      for (const import::ImportedTrack& t : result.tracks)
        if (t.track.frames.size() > 1) files.push_back(imported / t.output);
    } else {
      std::printf("visual_rates: %s or %s not found: no OpenFace tracks\n", openface.c_str(),
                  au_library.string().c_str());
    }
    const auto face = make_default_face();
    const FaceErrorMeter meter(*face, "default");
    const auto model = std::make_shared<const VisualModel>(meter.model());
    std::vector<Coder> coders = fapx_coders({4, 16}, false);
    for (Coder& c : baseline_coders({4, 16})) coders.push_back(std::move(c));
    const auto unbounded = std::make_shared<ElementBits>();
    const auto bounded = std::make_shared<ElementBits>();
    coders.push_back(patterns_only_coder("no bound", nullptr, 0, lambda, 1, 0, unbounded));
    char setting[64];
    std::snprintf(setting, sizeof setting, "bound %g mm%s%s", bound,
                  quant == 1 ? "" : (", Q" + std::to_string(quant)).c_str(),
                  region_quant == 0 ? "" : (", regions Q" + std::to_string(region_quant)).c_str());
    coders.push_back(
        patterns_only_coder(setting, model, bound, lambda, quant, region_quant, bounded));
    // --frontier: patterns-only at other bounds, to tell which of the checks any bound meets.
    const std::vector<double> sweep = {0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.5, 2, 3, 4};
    if (frontier)
      for (double b : sweep)
        coders.push_back(patterns_only_coder("bound " + short_number(b) + " mm", model, b, lambda,
                                             quant, region_quant, std::make_shared<ElementBits>()));
    const Comparison cmp = compare_files(files, coders, meter.as_measure());
    std::filesystem::remove_all(imported);

    std::printf(
        "visual_rates: %zu tracks of more than one frame under %s and %zu OpenFace tracks; "
        "default face (ES0 = 65 mm); bits/frame, then vertex error mean / p95 / worst, mm, as "
        "decoded\n",
        fap_tracks, data.c_str(), files.size() - fap_tracks);
    std::printf("%-28s", "track");
    const char* names[] = {"Q4", "Q16", "mpeg4 Q4", "mpeg4 Q16", "patterns, no bound", setting};
    constexpr std::size_t kColumns = std::size(names);
    for (const char* n : names) std::printf(" | %-26s", n);
    std::printf(" | <Q16 bits | <=Q16 worst | <Q4 mean\n");
    int failures = 0;
    auto print = [&](const std::string& name, const std::vector<RateDistortionRow>& rows) {
      std::printf("%-28s", name.substr(0, 28).c_str());
      for (std::size_t c = 0; c < kColumns; ++c) {
        const RateDistortionRow& r = rows[c];
        if (!r.note.empty() || !r.has_vertex_error) {
          std::printf(" | %-26s", r.note.substr(0, 26).c_str());
          continue;
        }
        std::printf(" | %6.1f %5.3f %5.3f %6.3f", r.bits_per_frame, r.vertex.all.mean_mm,
                    r.vertex.all.p95_mm, r.vertex.all.max_mm);
      }
      const RateDistortionRow& q4 = rows[0];
      const RateDistortionRow& q16 = rows[1];
      const RateDistortionRow& po = rows[5];
      const bool bits = po.bits_per_frame < q16.bits_per_frame;
      const bool worst = po.vertex.all.max_mm <= q16.vertex.all.max_mm;
      const bool mean = po.vertex.all.mean_mm < q4.vertex.all.mean_mm;
      failures += !bits + !worst + !mean;
      std::printf(" | %-9s | %-11s | %s\n", bits ? "yes" : "NO", worst ? "yes" : "NO",
                  mean ? "yes" : "NO");
    };
    for (const TrackComparison& t : cmp.tracks)
      print(std::filesystem::path(t.file).filename().string(), t.rows);
    // The averages (of the tracks' figures) over the .fap tracks, and over all of them.
    auto average_of = [&](std::size_t from, std::size_t to) {
      std::vector<RateDistortionRow> rows;
      for (std::size_t t = from; t < to; ++t)
        for (const RateDistortionRow& r : cmp.tracks[t].rows) rows.push_back(r);
      return average_rows(rows);
    };
    const int track_failures = failures;
    print("average, .fap tracks", average_of(0, fap_tracks));
    if (fap_tracks < files.size()) print("average, all tracks", average_of(0, files.size()));
    std::printf("visual_rates: %d of %zu per-track checks not met\n", track_failures,
                3 * files.size());
    if (frontier) {
      // Over every bound swept (the default's included): the lowest mean of a setting with
      // fewer bits than Q16 and a worst no larger than Q16's, against Q4's mean, and the
      // fewest bits of a setting whose mean is below Q4's, against Q16's bits.
      std::printf("frontier over the bounds %s", setting);
      for (double b : sweep) std::printf(", %s", short_number(b).c_str());
      std::printf(" mm:\n%-28s | %-36s | %s\n", "track", "lowest mean, bits < Q16, worst <= Q16",
                  "fewest bits, mean < Q4");
      for (const TrackComparison& t : cmp.tracks) {
        const RateDistortionRow& q4 = t.rows[0];
        const RateDistortionRow& q16 = t.rows[1];
        const RateDistortionRow* lowest = nullptr;
        const RateDistortionRow* fewest = nullptr;
        for (std::size_t c = kColumns - 1; c < t.rows.size(); ++c) {
          const RateDistortionRow& r = t.rows[c];
          if (r.bits_per_frame < q16.bits_per_frame &&
              r.vertex.all.max_mm <= q16.vertex.all.max_mm &&
              (!lowest || r.vertex.all.mean_mm < lowest->vertex.all.mean_mm))
            lowest = &r;
          if (r.vertex.all.mean_mm < q4.vertex.all.mean_mm &&
              (!fewest || r.bits_per_frame < fewest->bits_per_frame))
            fewest = &r;
        }
        char a[96] = "none", b[96] = "none";
        if (lowest)
          std::snprintf(a, sizeof a, "%.3f mm = %.1f x Q4's (%s)", lowest->vertex.all.mean_mm,
                        lowest->vertex.all.mean_mm / std::max(1e-12, q4.vertex.all.mean_mm),
                        lowest->setting.c_str());
        if (fewest)
          std::snprintf(b, sizeof b, "%.1f = %.2f x Q16's (%s)", fewest->bits_per_frame,
                        fewest->bits_per_frame / q16.bits_per_frame, fewest->setting.c_str());
        std::printf("%-28s | %-36s | %s\n",
                    std::filesystem::path(t.file).filename().string().substr(0, 28).c_str(), a, b);
      }
    }
    // What the bound costs, by syntax element, over all the tracks' frames.
    std::printf("bits/frame by element (all tracks):%-20s %10s %10s\n", "", "no bound", setting);
    for (std::size_t e = 0; e < kSyntaxElementCount; ++e)
      std::printf("  %-52s %10.2f %10.2f\n",
                  std::string(syntax_element_name(static_cast<SyntaxElement>(e))).c_str(),
                  unbounded->bits[e] / static_cast<double>(std::max(1L, unbounded->frames)),
                  bounded->bits[e] / static_cast<double>(std::max(1L, bounded->frames)));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "visual_rates: %s\n", e.what());
    return 1;
  }
}

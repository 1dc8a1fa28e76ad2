// fapx synth --grid: the paper's Fig. 4. Owner: face. The drawing is player/face/pattern_grid.
#include "cli/synth_grid.h"

#include <cstdio>
#include <memory>

#include "core/error.h"
#include "player/face/face.h"
#include "player/face/pattern_grid.h"
#include "player/face/visual_model.h"

namespace fapx::cli {

namespace {

std::string format_value(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

void run_synth_grid(const SynthGridRequest& request) {
  if (request.codebook == nullptr) throw Error("fapx synth --grid: no codebook");
  const PatternRegion* region = nullptr;
  std::string names;
  for (const PatternRegion& candidate : request.codebook->regions) {
    if (candidate.name == request.region) region = &candidate;
    names += (names.empty() ? "" : ", ") + candidate.name;
  }
  if (region == nullptr) {
    throw Error("fapx synth --grid: region '" + request.region +
                "' is not in the codebook (it has: " + names + ")");
  }
  if (region->patterns.empty())
    throw Error("fapx synth --grid: region " + region->name + " has no patterns");
  std::vector<std::unique_ptr<Face>> faces;
  std::vector<std::string> row_labels;
  const std::vector<std::string> face_names =
      request.faces.empty() ? std::vector<std::string>{"default"} : request.faces;
  for (const std::string& name : face_names) {
    faces.push_back(make_face(name));
    row_labels.push_back(name == "default" ? "default"
                                           : std::filesystem::path(name).stem().string());
  }
  std::vector<GridColumn> columns;
  columns.push_back({"neutral", FapFrame{}});
  for (size_t p = 0; p < region->patterns.size(); ++p) {
    const MotionPattern& pattern = region->patterns[p];
    std::string label = "pattern " + std::to_string(p + 1);
    // A codebook may give each pattern its own representative; the value applies to it.
    if (pattern.representative != region->representative && pattern.representative >= 0 &&
        static_cast<size_t>(pattern.representative) < region->faps.size()) {
      label += ": FAP " + std::to_string(region->faps[static_cast<size_t>(pattern.representative)]);
    }
    columns.push_back({label, pattern_frame(*region, pattern, request.representative_value)});
  }
  const int rep_fap = region->faps.at(static_cast<size_t>(region->representative));
  const std::string title = region->name + ": FAP " + std::to_string(rep_fap) + " = " +
                            format_value(request.representative_value) + " FAPU";
  std::vector<const Face*> rows;
  for (const auto& face : faces) rows.push_back(face.get());
  write_png(request.output, render_grid(rows, row_labels, columns, title, request.cell_size));
}

}  // namespace fapx::cli

// The visual bound on the real tracks (../shared/data/fap), measured on the default face's
// visual model (player/face/visual_model.h): patterns-only at its default keeps every region
// of every frame of every track within kDefaultMaxVisualError, and so does a tighter bound;
// so do two of the OpenFace tracks (../shared/data/openface) as `fapx import` makes them.
// A test of its own: the codec's tests do not link the face library.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <memory>

#include "codec/codec.h"
#include "codec_test_support.h"
#include "common/test_data.h"
#include "core/fap_file.h"
#include "patterns/import/import.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"

namespace fapx {
namespace {

TEST(VisualBoundRealData, EveryRegionOfEveryFrameWithinTheBound) {
  FAPX_REQUIRE_SHARED_DATA(data);
  const auto face = make_default_face();
  const auto model = std::make_shared<const VisualModel>(build_visual_model(*face, "default"));
  long frames = 0;
  int tracks = 0;
  double worst_without = 0;
  for (const auto& file : find_fap_files(std::array{(data / "fap").string()})) {
    const Track track = read_fap_file(file).track;
    if (track.frames.size() < 2) continue;
    ++tracks;
    frames += static_cast<long>(track.frames.size());
    EncodeOptions plain;
    plain.patterns_only = true;
    const DecodedStream unbounded =
        decode_stream(encode_track(track, default_codebook(), plain), file.string());
    for (double e :
         testing::region_visual_errors(track, unbounded.track, default_codebook(), *model))
      worst_without = std::max(worst_without, e);
    for (const double bound : {kDefaultMaxVisualError, 0.5}) {
      EncodeOptions options = plain;
      options.visual_model = model;
      options.max_visual_error = bound;
      const DecodedStream decoded =
          decode_stream(encode_track(track, default_codebook(), options), file.string());
      ASSERT_TRUE(decoded.warnings.empty()) << file;
      ASSERT_EQ(decoded.track.frames.size(), track.frames.size()) << file;
      const std::vector<double> errors =
          testing::region_visual_errors(track, decoded.track, default_codebook(), *model);
      for (std::size_t f = 0; f < errors.size(); ++f)
        ASSERT_LE(errors[f], bound + 1e-9) << file << " frame " << f << " bound " << bound;
    }
  }
  EXPECT_GE(tracks, 15);
  EXPECT_GT(frames, 900);
  // Without the bound the patterns alone leave regions far beyond it.
  EXPECT_GT(worst_without, 4 * kDefaultMaxVisualError);
}

TEST(VisualBoundRealData, OpenFaceTracksWithinTheBound) {
  FAPX_REQUIRE_SHARED_DATA(data);
  const auto face = make_default_face();
  const auto model = std::make_shared<const VisualModel>(build_visual_model(*face, "default"));
  import::ImportOptions import_options;
  import_options.au_library = data / "greta/aulibrary.xml";
  // Two of the three (1,205 frames; the third, 1,801 frames at 60 fps, is in
  // bench/codec/visual_rates), to keep the test to seconds.
  const import::ImportResult imported = import::import_inputs(
      {data / "openface/demo.csv", data / "openface/head_test.csv"}, import_options);
  ASSERT_EQ(imported.tracks.size(), 2u);
  for (const import::ImportedTrack& t : imported.tracks) {
    EncodeOptions options;
    options.patterns_only = true;
    options.visual_model = model;
    const DecodedStream decoded =
        decode_stream(encode_track(t.track, default_codebook(), options), t.source);
    ASSERT_TRUE(decoded.warnings.empty()) << t.source;
    ASSERT_EQ(decoded.track.frames.size(), t.track.frames.size()) << t.source;
    const std::vector<double> errors =
        testing::region_visual_errors(t.track, decoded.track, default_codebook(), *model);
    ASSERT_EQ(errors.size(), t.track.frames.size()) << t.source;
    for (std::size_t f = 0; f < errors.size(); ++f)
      ASSERT_LE(errors[f], kDefaultMaxVisualError + 1e-9) << t.source << " frame " << f;
  }
}

}  // namespace
}  // namespace fapx

// The public API (include/fapx/) gives what the libraries under it give: the same stream
// bytes, the same decoded frames, the same codebook, meshes and pictures.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "codec/codec.h"
#include "codec/frame_syntax.h"
#include "codec/visual_bound.h"
#include "common/test_data.h"
#include "core/fap_file.h"
#include "fapx/fapx.h"
#include "patterns/codebook.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"
#include "player/playback/scene.h"

namespace {

using fapx::testing::binary_dir;
using fapx::testing::source_dir;

std::filesystem::path sample() { return source_dir() / "samples" / "smile_blink.fap"; }

void expect_same_frames(const fapx::api::Track& a, const fapx::Track& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    EXPECT_EQ(a.frames[f].mask, b.frames[f].mask) << "frame " << f;
    for (int fap = 3; fap <= fapx::api::kFapCount; ++fap) {
      if (b.frames[f].has(fap)) {
        EXPECT_EQ(a.frames[f].get(fap), b.frames[f].get(fap));
      }
    }
  }
}

TEST(Api, ReadTrackAndTrackReaderGiveTheLibrarysFrames) {
  const fapx::Track internal = fapx::read_fap_file(sample()).track;
  const fapx::api::Track track = fapx::api::read_track(sample());
  EXPECT_EQ(track.name, internal.name);
  EXPECT_EQ(track.fps, internal.fps);
  expect_same_frames(track, internal);

  std::ifstream in(sample());
  fapx::api::TrackReader reader(in, "sample");
  EXPECT_EQ(reader.header().name, internal.name);
  fapx::api::Track incremental;
  long number = 0;
  while (auto frame = reader.next(&number)) {
    incremental.frames.push_back(*frame);
    ASSERT_LE(incremental.frames.size(), internal.frames.size());
  }
  expect_same_frames(incremental, internal);
  EXPECT_EQ(fapx::api::fap_name(3), "open_jaw");
  EXPECT_THROW(fapx::api::fap_name(69), std::out_of_range);
}

TEST(Api, WriteTrackRoundTrips) {
  const fapx::api::Track track = fapx::api::read_track(sample());
  const std::filesystem::path out = binary_dir() / "api_test_roundtrip.fap";
  fapx::api::write_track(out, track);
  expect_same_frames(fapx::api::read_track(out), fapx::read_fap_file(sample()).track);
  std::filesystem::remove(out);
}

TEST(Api, EncoderGivesTheLibrarysBytesAndDecoderItsFrames) {
  const fapx::Track internal = fapx::read_fap_file(sample()).track;
  const fapx::api::Track track = fapx::api::read_track(sample());
  fapx::api::EncodeOptions options;
  options.quant = 2;
  fapx::EncodeOptions internal_options;
  internal_options.quant = 2;
  const std::vector<std::uint8_t> expected =
      fapx::encode_track(internal, fapx::default_codebook(), internal_options);
  EXPECT_EQ(fapx::api::encode(track, options), expected);

  fapx::api::Encoder encoder({track.version, track.name, track.fps}, options);
  std::vector<std::uint8_t> bytes;
  for (std::size_t f = 0; f < track.frames.size(); ++f)
    encoder.push(track.frames[f], static_cast<long>(f), bytes);
  encoder.finish(bytes);
  EXPECT_EQ(bytes, expected);

  const fapx::DecodedStream reference = fapx::decode_stream(expected, "s");
  fapx::api::Track decoded;
  std::uint64_t bits = 0;
  fapx::api::Decoder decoder(
      "s", [&](const fapx::api::Frame& frame, long, const fapx::api::FrameStats& stats) {
        decoded.frames.push_back(frame);
        bits += stats.bits;
      });
  for (std::size_t at = 0; at < bytes.size(); at += 7)  // as a socket hands bytes over
    decoder.feed(std::span(bytes).subspan(at, std::min<std::size_t>(7, bytes.size() - at)));
  decoder.finish();
  expect_same_frames(decoded, reference.track);
  EXPECT_EQ(bits, 8 * bytes.size() - reference.stats.header_bits);
  ASSERT_TRUE(decoder.has_info());
  const fapx::api::StreamInfo info = decoder.info();
  EXPECT_EQ(info.fap_quant, 2);
  EXPECT_EQ(info.codebook_hash, fapx::api::default_codebook_hash());
  EXPECT_EQ(info.version.major, fapx::api::bitstream_version().major);
  EXPECT_EQ(info.version.minor, 2);  // the lowest that holds codebook_check
  EXPECT_LE(info.version.minor, fapx::api::bitstream_version().minor);
  expect_same_frames(fapx::api::decode(bytes), reference.track);
}

// Patterns-only through the API keeps the CLI's visual bound on the default face, and
// max_visual_error 0 gives the unbounded stream.
TEST(Api, PatternsOnlyKeepsTheVisualBoundByDefault) {
  const fapx::Track internal = fapx::read_fap_file(sample()).track;
  const fapx::api::Track track = fapx::api::read_track(sample());
  fapx::api::EncodeOptions options;
  options.patterns_only = true;
  EXPECT_EQ(options.max_visual_error, fapx::kDefaultMaxVisualError);
  EXPECT_EQ(options.face, "default");

  fapx::EncodeOptions bounded;
  bounded.patterns_only = true;
  const auto face = fapx::make_default_face();
  bounded.visual_model =
      std::make_shared<const fapx::VisualModel>(fapx::build_visual_model(*face, "default"));
  const std::vector<std::uint8_t> with_bound =
      fapx::encode_track(internal, fapx::default_codebook(), bounded);
  EXPECT_EQ(fapx::api::encode(track, options), with_bound);
  // Its regions have steps of their own (bitstream 2.3), which the stream info reports.
  fapx::api::Decoder decoder("s",
                             [](const fapx::api::Frame&, long, const fapx::api::FrameStats&) {});
  decoder.feed(with_bound);
  decoder.finish();
  ASSERT_TRUE(decoder.has_info());
  EXPECT_EQ(decoder.info().version.minor, 3);
  EXPECT_EQ(decoder.info().fap_quant, 1);
  EXPECT_EQ(decoder.info().region_quant,
            fapx::codec::region_quant_for(
                fapx::codec::make_coding_params(fapx::default_codebook(), 0, 1, 0, false, {}, "t"),
                *bounded.visual_model, fapx::kDefaultMaxVisualError));
  EXPECT_GT(decoder.info().region_quant, 1);

  options.max_visual_error = 0;
  fapx::EncodeOptions unbounded;
  unbounded.patterns_only = true;
  const std::vector<std::uint8_t> without =
      fapx::encode_track(internal, fapx::default_codebook(), unbounded);
  EXPECT_EQ(fapx::api::encode(track, options), without);
  EXPECT_NE(with_bound, without);

  options.max_visual_error = 1;
  options.face = (binary_dir() / "no-such-face.wfm").string();
  EXPECT_THROW(fapx::api::encode(track, options), std::runtime_error);
}

TEST(Api, CodebookIsTheBuiltInOne) {
  const fapx::api::Codebook book = fapx::api::Codebook::builtin();
  EXPECT_EQ(book.hash(), fapx::codebook_hash(fapx::default_codebook()));
  EXPECT_EQ(fapx::api::hex(book.hash()).size(), 16u);
  const auto regions = book.regions();
  ASSERT_EQ(regions.size(), fapx::default_codebook().regions.size());
  for (std::size_t r = 0; r < regions.size(); ++r) {
    EXPECT_EQ(regions[r].name, fapx::default_codebook().regions[r].name);
    EXPECT_EQ(regions[r].patterns,
              static_cast<int>(fapx::default_codebook().regions[r].patterns.size()));
  }
  EXPECT_THROW(fapx::api::Codebook::load(binary_dir() / "no_such.fapp"), std::runtime_error);
}

TEST(Api, FaceAndRendererDrawWhatThePlayerDraws) {
  const fapx::Track internal = fapx::read_fap_file(sample()).track;
  const fapx::api::Track track = fapx::api::read_track(sample());
  const std::size_t f = track.frames.size() / 2;

  const fapx::api::Face face = fapx::api::Face::builtin();
  fapx::api::Mesh mesh;
  face.deform(track.frames[f], mesh);
  const std::unique_ptr<fapx::Face> reference = fapx::make_default_face();
  fapx::Mesh expected;
  reference->deform(internal.frames[f], expected);
  ASSERT_EQ(mesh.positions.size(), expected.positions.size());
  ASSERT_EQ(mesh.triangles, expected.triangles);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    EXPECT_EQ(mesh.positions[v][0], expected.positions[v].x());
    EXPECT_EQ(mesh.positions[v][1], expected.positions[v].y());
    EXPECT_EQ(mesh.positions[v][2], expected.positions[v].z());
  }
  EXPECT_EQ(face.neutral().positions.size(), reference->neutral().positions.size());

  fapx::api::FrameRenderer renderer;
  fapx::api::Image image;
  renderer.render(track.frames[f], 160, 120, image);
  fapx::FaceScene scene("default");
  fapx::Image expected_image;
  scene.render(internal.frames[f], 160, 120, expected_image);
  EXPECT_EQ(image.width, 160);
  EXPECT_EQ(image.height, 120);
  EXPECT_EQ(image.rgba, expected_image.rgba);
}

}  // namespace

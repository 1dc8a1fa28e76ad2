// fapx export (player/gltf/): the GLB read back by a small reader (glb_reader.h) must give,
// at every key checked, the positions Face::deform gives; the FAPs measured linear must be
// linear on frames the measurement did not see; and a frame read back from the file, drawn
// by the rasteriser, must look like `fapx render`'s frame of it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/test_data.h"
#include "core/error.h"
#include "core/error_kinds.h"
#include "core/fap_table.h"
#include "gltf/glb_reader.h"
#include "player/face/face.h"
#include "player/face/visual_model.h"
#include "player/gltf/gltf_export.h"
#include "player/image.h"
#include "player/playback/frame_source.h"
#include "player/playback/scene.h"
#include "player/raster/renderer.h"

namespace fapx {
namespace {

using testing::Glb;
using testing::read_glb;

std::filesystem::path out_dir() {
  const std::filesystem::path dir = testing::binary_dir() / "tests" / "gltf" / "out";
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path sample() { return testing::source_dir() / "samples" / "smile_blink.fap"; }

std::vector<FapFrame> read_frames(const std::filesystem::path& path, double* fps = nullptr) {
  std::unique_ptr<FrameSource> source = FrameSource::open(path);
  source->wait_until_complete();
  std::vector<FapFrame> frames(source->available());
  FrameInfo info;
  for (std::size_t k = 0; k < frames.size(); ++k) source->get(k, &frames[k], &info);
  if (fps != nullptr) *fps = source->fps();
  return frames;
}

double extent(const Face& face) {
  double e = 0;
  for (const Eigen::Vector3f& p : face.neutral().positions)
    e = std::max(e, static_cast<double>(p.cwiseAbs().maxCoeff()));
  return e;
}

// Float precision of a position summed from a few weighted targets: the export drops
// residuals below 1e-6 x extent (spec/gltf.md), and the sums round a few times.
double key_tolerance(const Face& face) { return 3e-6 * extent(face); }

double max_difference(const std::vector<Eigen::Vector3f>& a,
                      const std::vector<Eigen::Vector3f>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, static_cast<double>((a[i] - b[i]).cwiseAbs().maxCoeff()));
  return worst;
}

// Exports frames on face to path through build_gltf + glb_bytes, reads the file back.
Glb export_and_read(const Face& face, const std::vector<FapFrame>& frames, double fps,
                    const std::filesystem::path& path, GltfStats* stats = nullptr) {
  const GltfAsset asset = build_gltf(face, measure_linearity(face), frames, fps, {});
  const std::vector<std::uint8_t> bytes = glb_bytes(asset);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  if (stats != nullptr) *stats = asset.stats;
  return read_glb(path);
}

// Whether a baked target has weight at key.
bool key_is_baked(const Glb& glb, std::size_t key) {
  const nlohmann::json& mesh = glb.json.at("meshes").at(0);
  if (!mesh.contains("extras")) return false;  // no morph targets
  const nlohmann::json& names = mesh["extras"].at("targetNames");
  const nlohmann::json& animation = glb.json["animations"][0];
  for (const auto& channel : animation["channels"]) {
    if (channel["target"]["path"] != "weights") continue;
    const std::vector<float> w = testing::read_floats(
        glb, animation["samplers"][channel["sampler"].get<std::size_t>()]["output"]);
    for (std::size_t t = 0; t < names.size(); ++t) {
      if (names[t].get<std::string>().rfind("frame_", 0) == 0 &&
          w.at(key * names.size() + t) != 0.0f)
        return true;
    }
  }
  return false;
}

// The keys given (and the first and last) against Face::deform.
void expect_keys_are_deform(const Face& face, const std::vector<FapFrame>& frames, const Glb& glb,
                            std::vector<std::size_t> keys = {}) {
  keys.push_back(0);
  keys.push_back(frames.size() - 1);
  Mesh mesh;
  std::vector<bool> drawn(face.neutral().positions.size(), false);
  for (const auto& t : face.neutral().triangles)
    for (const std::uint32_t v : t) drawn[v] = true;
  for (const std::size_t key : keys) {
    face.deform(frames[key], mesh);
    const std::vector<Eigen::Vector3f> shown = testing::positions_at_key(glb, key);
    EXPECT_LE(max_difference(shown, mesh.positions), key_tolerance(face)) << "key " << key;
    // Normals: deform's where the key is baked (within the 1e-4 dropped per component),
    // near them where the FAP targets' normal differences are summed.
    const std::vector<Eigen::Vector3f> normals = testing::positions_at_key(glb, key, "NORMAL");
    const bool baked = key_is_baked(glb, key);
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < normals.size(); ++i) {
      if (!drawn[i]) continue;  // a vertex of no triangle
      const double d = (normals[i] - mesh.normals[i].normalized()).norm();
      worst = std::max(worst, d);
      sum += d;
    }
    const double mean = sum / static_cast<double>(normals.size());
    if (baked) {
      EXPECT_LE(worst, 1e-3) << "key " << key << " (baked)";
    } else {
      EXPECT_LE(worst, 0.05) << "key " << key << " (FAP targets only)";
    }
    std::printf("key %zu%s: normals differ by %.2g at most, %.2g on average\n", key,
                baked ? " (baked)" : "", worst, mean);
  }
}

// Layout and counts of an exported track.
void expect_layout(const Face& face, const std::vector<FapFrame>& frames, double fps,
                   const Glb& glb, const GltfStats& stats) {
  EXPECT_EQ(glb.version, 2u);
  EXPECT_EQ(glb.declared_length, glb.file_length);
  const nlohmann::json& j = glb.json;
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("asset").at("version"), "2.0");
  EXPECT_EQ(j.at("buffers").at(0).at("byteLength").get<std::size_t>(), glb.bin.size());
  const auto& accessors = j.at("accessors");
  const auto count = [&](int index) {
    return accessors.at(static_cast<std::size_t>(index)).at("count").get<std::size_t>();
  };
  const auto& primitive = j.at("meshes").at(0).at("primitives").at(0);
  const std::size_t vertices = face.neutral().positions.size();
  EXPECT_EQ(count(primitive["attributes"]["POSITION"]), vertices);
  EXPECT_EQ(count(primitive["attributes"]["NORMAL"]), vertices);
  EXPECT_EQ(count(primitive["attributes"]["COLOR_0"]), vertices);
  EXPECT_EQ(count(primitive["indices"]), 3 * face.neutral().triangles.size());
  EXPECT_EQ(testing::read_indices(glb, primitive["indices"]).size(),
            3 * face.neutral().triangles.size());
  const std::size_t targets = primitive.contains("targets") ? primitive["targets"].size() : 0;
  EXPECT_EQ(targets, stats.linear_targets + stats.baked_targets);
  for (std::size_t t = 0; t < targets; ++t)
    EXPECT_EQ(count(primitive["targets"][t]["POSITION"]), vertices);
  if (targets > 0) {
    EXPECT_EQ(j["meshes"][0]["extras"]["targetNames"].size(), targets);
  }
  const auto& animation = j.at("animations").at(0);
  for (const auto& channel : animation.at("channels")) {
    const auto& sampler = animation["samplers"].at(channel.at("sampler").get<std::size_t>());
    const std::vector<float> times = testing::read_floats(glb, sampler.at("input"));
    ASSERT_EQ(times.size(), frames.size());
    for (std::size_t k = 0; k < times.size(); ++k)
      EXPECT_FLOAT_EQ(times[k], static_cast<float>(static_cast<double>(k) / fps));
    const std::string path = channel["target"]["path"];
    const std::size_t per_key = path == "weights" ? targets : path == "rotation" ? 4 : 0;
    EXPECT_EQ(testing::read_floats(glb, sampler.at("output")).size(), frames.size() * per_key)
        << path;
  }
}

TEST(GltfExport, SampleOnTheDefaultFace) {
  const std::unique_ptr<Face> face = make_default_face();
  double fps = 0;
  const std::vector<FapFrame> frames = read_frames(sample(), &fps);
  GltfStats stats;
  const Glb glb = export_and_read(*face, frames, fps, out_dir() / "smile_default.glb", &stats);
  expect_layout(*face, frames, fps, glb, stats);
  expect_keys_are_deform(*face, frames, glb, {frames.size() / 2});
  EXPECT_LE(stats.max_reconstruction_error, key_tolerance(*face));
  EXPECT_GT(stats.linear_targets, 0u);  // the brows
  EXPECT_GT(stats.baked_frames, 0u);    // the blended lips
}

TEST(GltfExport, RealTracksOnBothFaces) {
  FAPX_REQUIRE_SHARED_DATA(data);
  std::vector<std::unique_ptr<Face>> faces;
  faces.push_back(make_default_face());
  faces.push_back(load_candide3(data / "faces" / "candide3" / "candide3.wfm"));
  for (const char* track : {"xface/joy.fap", "cohn-kanade-derived/S100_surp.fap"}) {
    double fps = 0;
    const std::vector<FapFrame> frames = read_frames(data / "fap" / track, &fps);
    for (std::size_t f = 0; f < faces.size(); ++f) {
      SCOPED_TRACE(std::string(track) + (f == 0 ? " on the default face" : " on CANDIDE-3"));
      GltfStats stats;
      const Glb glb = export_and_read(*faces[f], frames, fps, out_dir() / "real.glb", &stats);
      expect_layout(*faces[f], frames, fps, glb, stats);
      expect_keys_are_deform(*faces[f], frames, glb, {frames.size() / 3});
    }
  }
}

TEST(GltfExport, VisemesAndExpressionsAreExpandedAsDeformDoes) {
  const std::unique_ptr<Face> face = make_default_face();
  std::vector<FapFrame> frames(3);
  frames[1].mask.set(0);
  frames[1].viseme = {3, 9, 40, 0};
  frames[1].set(31, 80.0);
  frames[2].mask.set(1);
  frames[2].expression = {1, 63, 6, 20, 0, 0};
  frames[2].set(32, 60.0);
  const Glb glb = export_and_read(*face, frames, 25.0, out_dir() / "high_level.glb");
  expect_keys_are_deform(*face, frames, glb, {1, 2});
}

// FAPs measured linear, on frames the measurement did not use (another seed, other values).
void expect_linear_faps_hold(const Face& face) {
  const LinearModel model = measure_linearity(face);
  std::mt19937 random(7u);
  Mesh with, without;
  for (std::size_t j = 0; j < model.faps.size(); ++j) {
    const int fap = model.faps[j];
    FapFrame frame;
    for (int other = 3; other <= kFapCount; ++other) {
      if (other == fap || (other >= 48 && other <= 50) || random() % 3 == 0) continue;
      const double u = std::uniform_real_distribution<double>(-0.7, 0.7)(random);
      frame.set(other, std::round((fap_info(other).unidirectional ? std::abs(u) : u) *
                                  fap_info(other).inter_range));
    }
    face.deform(frame, without);
    const double value = 0.8 * model.probes[j];
    frame.set(fap, value);
    face.deform(frame, with);
    double worst = 0;
    for (std::size_t i = 0; i < with.positions.size(); ++i) {
      const Eigen::Vector3f expected =
          without.positions[i] + static_cast<float>(value / model.probes[j]) * model.targets[j][i];
      worst = std::max(worst,
                       static_cast<double>((with.positions[i] - expected).cwiseAbs().maxCoeff()));
    }
    EXPECT_LE(worst, 4 * model.tolerance) << "FAP " << fap;
  }
}

const FapLinearity& row_of(const LinearModel& model, int fap) {
  return *std::find_if(model.rows.begin(), model.rows.end(),
                       [&](const FapLinearity& r) { return r.fap == fap; });
}

TEST(GltfLinearity, DefaultFace) {
  const std::unique_ptr<Face> face = make_default_face();
  const LinearModel model = measure_linearity(*face);
  EXPECT_EQ(model.rows.size(), 63u);       // 3-68 without 48-50
  EXPECT_TRUE(row_of(model, 31).linear);   // a brow: a linear unit
  EXPECT_FALSE(row_of(model, 23).linear);  // an eyeball's turn
  EXPECT_FALSE(row_of(model, 5).linear);   // an inner lip: blended
  EXPECT_GT(row_of(model, 5).error, 10 * model.tolerance);
  expect_linear_faps_hold(*face);
}

TEST(GltfLinearity, Candide3) {
  FAPX_REQUIRE_SHARED_DATA(data);
  const std::unique_ptr<Face> face = load_candide3(data / "faces" / "candide3" / "candide3.wfm");
  const LinearModel model = measure_linearity(*face);
  EXPECT_TRUE(row_of(model, 5).linear);  // the file's own unit
  EXPECT_FALSE(row_of(model, 23).linear);
  EXPECT_EQ(row_of(model, 43).vertices, 0u);  // no tongue
  expect_linear_faps_hold(*face);
}

// A track of brows only is all morph weights: nothing baked.
TEST(GltfExport, LinearFapsNeedNoBakedTargets) {
  const std::unique_ptr<Face> face = make_default_face();
  std::vector<FapFrame> frames(20);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    for (int fap = 31; fap <= 36; ++fap)
      frames[k].set(fap, 15.0 * static_cast<double>(k) - 40.0 * (fap % 2));
  }
  GltfStats stats;
  const Glb glb = export_and_read(*face, frames, 25.0, out_dir() / "brows.glb", &stats);
  EXPECT_EQ(stats.baked_values, 0u);  // no frame's positions baked
  EXPECT_EQ(stats.baked_frames, stats.normal_baked_frames);
  EXPECT_LT(stats.baked_frames, frames.size());
  EXPECT_EQ(stats.linear_targets, 6u);
  expect_keys_are_deform(*face, frames, glb, {7});
}

// The head's turn is the node's rotation: on the default face only the neck, which turns
// less than the head, is baked; on CANDIDE-3, which turns rigidly, no position.
TEST(GltfExport, HeadRotationIsTheNodes) {
  std::vector<FapFrame> frames(12);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double s = static_cast<double>(k);
    frames[k].set(48, 3000.0 * s);
    frames[k].set(49, -2000.0 * s);
    frames[k].set(50, 1000.0 * s);
  }
  std::vector<std::unique_ptr<Face>> faces;
  faces.push_back(make_default_face());
  const std::filesystem::path data = testing::shared_data_dir();
  if (!data.empty()) faces.push_back(load_candide3(data / "faces" / "candide3" / "candide3.wfm"));
  for (std::size_t f = 0; f < faces.size(); ++f) {
    GltfStats stats;
    const Glb glb = export_and_read(*faces[f], frames, 25.0, out_dir() / "head.glb", &stats);
    EXPECT_TRUE(stats.head_rotation);
    EXPECT_EQ(stats.linear_targets, 0u);
    if (f == 0) {
      EXPECT_GT(stats.baked_frames, 0u);
      EXPECT_LT(stats.baked_values, stats.baked_targets * stats.vertices / 5);  // the neck
    } else {
      // Every position is the node's turn; only normals may be baked (CANDIDE-3's two-sided
      // sheet shows whichever side faces the viewer, which a turn changes).
      EXPECT_EQ(stats.baked_values, 0u);
      EXPECT_EQ(stats.baked_frames, stats.normal_baked_frames);
    }
    expect_keys_are_deform(*faces[f], frames, glb, {5});
    // The node's rotation at the last key: pitch about x, yaw about y, roll about z.
    const auto& animation = glb.json["animations"][0];
    for (const auto& channel : animation["channels"]) {
      if (channel["target"]["path"] != "rotation") continue;
      const std::vector<float> q = testing::read_floats(
          glb, animation["samplers"][channel["sampler"].get<std::size_t>()]["output"]);
      const double au = 1e-5 * 11.0;
      const Eigen::Quaterniond expected = Eigen::AngleAxisd(-2000 * au, Eigen::Vector3d::UnitY()) *
                                          Eigen::AngleAxisd(3000 * au, Eigen::Vector3d::UnitX()) *
                                          Eigen::AngleAxisd(1000 * au, Eigen::Vector3d::UnitZ());
      EXPECT_NEAR(q[4 * 11 + 0], expected.x(), 1e-6);
      EXPECT_NEAR(q[4 * 11 + 1], expected.y(), 1e-6);
      EXPECT_NEAR(q[4 * 11 + 2], expected.z(), 1e-6);
      EXPECT_NEAR(q[4 * 11 + 3], expected.w(), 1e-6);
    }
  }
}

TEST(GltfExport, EqualFramesShareOneBakedTarget) {
  const std::unique_ptr<Face> face = make_default_face();
  std::vector<FapFrame> frames(6);
  for (std::size_t k = 0; k < frames.size(); ++k) frames[k].set(5, k % 2 == 0 ? 200.0 : -150.0);
  GltfStats stats;
  const Glb glb = export_and_read(*face, frames, 25.0, out_dir() / "shared.glb", &stats);
  EXPECT_EQ(stats.baked_frames, 6u);
  EXPECT_EQ(stats.baked_targets, 2u);
  expect_keys_are_deform(*face, frames, glb, {1, 2, 3});
}

TEST(GltfExport, JobWritesGlbAndGltfWithItsBin) {
  GltfExportJob job;
  job.input = sample();
  job.output = out_dir() / "job.glb";
  job.first = 5;
  job.last = 30;
  const GltfStats stats = run_gltf_export(job);
  EXPECT_EQ(stats.frames, 25u);
  const Glb glb = read_glb(job.output);
  const std::unique_ptr<Face> face = make_default_face();
  std::vector<FapFrame> frames = read_frames(sample());
  frames = std::vector<FapFrame>(frames.begin() + 5, frames.begin() + 30);
  expect_keys_are_deform(*face, frames, glb);

  job.output = out_dir() / "job.gltf";
  std::filesystem::remove(out_dir() / "job.bin");
  run_gltf_export(job);
  std::ifstream in(job.output);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["buffers"][0]["uri"], "job.bin");
  EXPECT_EQ(j["buffers"][0]["byteLength"].get<std::uintmax_t>(),
            std::filesystem::file_size(out_dir() / "job.bin"));
  EXPECT_EQ(j["accessors"], glb.json["accessors"]);
}

TEST(GltfExport, Refusals) {
  GltfExportJob job;
  job.input = sample();
  job.output = out_dir() / "face.obj";
  EXPECT_THROW(run_gltf_export(job), UsageError);
  job.output = out_dir() / "face.glb";
  job.first = 200;
  try {
    run_gltf_export(job);
    ADD_FAILURE() << "an empty selection was exported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("select nothing of 75 frames"), std::string::npos)
        << e.what();
  }
  const std::unique_ptr<Face> face = make_default_face();
  const LinearModel model = measure_linearity(*face);
  EXPECT_THROW(build_gltf(*face, model, {}, 25.0, {}), Error);
  EXPECT_THROW(build_gltf(*face, model, std::vector<FapFrame>(2), 0.0, {}), Error);
  // An asset beyond the size limit is refused, naming the frame where it passed it.
  std::vector<FapFrame> lips(10);
  for (std::size_t k = 0; k < lips.size(); ++k) lips[k].set(5, 20.0 * static_cast<double>(k));
  GltfOptions small;
  small.max_bytes = 10'000;
  try {
    build_gltf(*face, model, lips, 25.0, small);
    ADD_FAILURE() << "an asset over the limit was built";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("passes 0 MiB at frame"), std::string::npos) << e.what();
  }
  small.max_bytes = 100'000'000;
  EXPECT_NO_THROW(build_gltf(*face, model, lips, 25.0, small));
}

// The look: a frame read back from the GLB and drawn by the rasteriser, beside fapx render's
// drawing of the same frame (FaceScene), written side by side to out/NAME.png. Returns the
// mean difference per channel (of 255).
double look(const std::string& face_spec, std::vector<FapFrame> frames, double fps, std::size_t key,
            const std::string& name) {
  const std::unique_ptr<Face> face = make_face(face_spec);
  const Glb glb = export_and_read(*face, frames, fps, out_dir() / (name + ".glb"));
  Mesh mesh = face->neutral();
  mesh.positions = testing::positions_at_key(glb, key);
  recompute_normals(mesh);
  // FaceScene's camera: the neutral head down to a little below the chin.
  const float chin = face->feature_points().at("2.1").y();
  float top = chin;
  for (const Eigen::Vector3f& p : face->neutral().positions) top = std::max(top, p.y());
  Mesh framing;
  for (const Eigen::Vector3f& p : face->neutral().positions)
    if (p.y() >= chin - 0.08f * (top - chin)) framing.positions.push_back(p);
  const int w = 320, h = 240;
  RenderOptions options;
  options.width = w;
  options.height = h;
  options.cull_back_faces = face_spec == "default";  // as FaceScene
  const Image from_glb =
      render(mesh, frame_mesh(framing, static_cast<float>(w) / h, 1.08f), options);
  FaceScene scene(face_spec);
  Image from_render;
  scene.render(frames[key], w, h, from_render);
  EXPECT_EQ(from_render.rgba.size(), from_glb.rgba.size());
  if (from_render.rgba.size() != from_glb.rgba.size()) return 255;
  double sum = 0;
  for (std::size_t i = 0; i < from_glb.rgba.size(); ++i)
    sum += std::abs(static_cast<int>(from_glb.rgba[i]) - static_cast<int>(from_render.rgba[i]));
  Image both(2 * w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::copy_n(from_glb.pixel(x, y), 4, both.pixel(x, y));
      std::copy_n(from_render.pixel(x, y), 4, both.pixel(x + w, y));
    }
  }
  write_png(out_dir() / (name + ".png"), both);
  return sum / static_cast<double>(from_glb.rgba.size());
}

// Frame 40 of the sample (smile, jaw, blink) with a head turn added, so the node shows.
TEST(GltfLook, SampleFrameBesideRender) {
  double fps = 0;
  std::vector<FapFrame> frames = read_frames(sample(), &fps);
  frames[40].set(49, 30000.0);
  EXPECT_LT(look("default", frames, fps, 40, "look_sample_default"), 0.05);
}

TEST(GltfLook, RealFrameBesideRenderOnBothFaces) {
  FAPX_REQUIRE_SHARED_DATA(data);
  double fps = 0;
  const std::vector<FapFrame> frames = read_frames(data / "fap" / "xface" / "joy.fap", &fps);
  EXPECT_LT(look("default", frames, fps, 60, "look_joy_default"), 0.05);
  EXPECT_LT(look((data / "faces" / "candide3" / "candide3.wfm").string(), frames, fps, 60,
                 "look_joy_candide3"),
            0.05);
}

}  // namespace
}  // namespace fapx

// The default face's blending: a feature point moves by its own FAP only, however many
// FAPs act around it; lips press instead of crossing; unidirectional FAPs stop at 0.
// The cases are the ones measured on the summed falloffs (issue 14).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/fap_table.h"
#include "player/face/face.h"
#include "player/face/pattern_grid.h"
#include "player/raster/renderer.h"

namespace fapx {
namespace {

const Face& face() {
  static const std::unique_ptr<Face> instance = make_default_face();
  return *instance;
}

Mesh deformed(const std::vector<std::pair<int, double>>& faps) {
  FapFrame frame;
  for (const auto& [fap, value] : faps) frame.set(fap, value);
  Mesh out;
  face().deform(frame, out);
  return out;
}

float moved_y(const Mesh& mesh, const std::string& point) {
  const std::uint32_t v = face().feature_vertices().at(point);
  return mesh.positions[v].y() - face().neutral().positions[v].y();
}

// The two copies of the mouth row (upper lip's, lower lip's): vertices at one neutral place.
std::vector<std::pair<std::uint32_t, std::uint32_t>> slit_pairs() {
  const Mesh& neutral = face().neutral();
  const float mouth_y = face().feature_points().at("2.2").y();
  std::vector<std::uint32_t> row;
  for (std::uint32_t v = 0; v < neutral.positions.size(); ++v) {
    if (std::abs(neutral.positions[v].y() - mouth_y) < 1e-6f && neutral.positions[v].z() > 0)
      row.push_back(v);
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (size_t i = 0; i < row.size(); ++i) {
    for (size_t j = i + 1; j < row.size(); ++j) {
      if (neutral.positions[row[i]] == neutral.positions[row[j]]) pairs.push_back({row[i], row[j]});
    }
  }
  return pairs;  // the upper copy first (the original vertex, added before its copy)
}

TEST(Blending, EqualLowerLipFapsMoveEachPointByItsOwnValue) {
  // Summed, 5 = 10 = 11 = -300 moved 2.3 by 323 MNS and 2.8 / 2.9 by 413.
  const float mns = face().fapu().mns;
  const Mesh mesh = deformed({{5, -300}, {10, -300}, {11, -300}});
  for (const char* point : {"2.3", "2.8", "2.9"}) {
    EXPECT_NEAR(moved_y(mesh, point), -300.0f * mns, 1e-4f * 300.0f * mns) << point;
  }
}

TEST(Blending, EqualUpperAndOuterLipFapsMoveEachPointByItsOwnValue) {
  const float mns = face().fapu().mns;
  // Summed, 4 = 8 = 9 = +200 moved 2.6 / 2.7 by 276 (the lower lip open, so no contact).
  const Mesh upper = deformed({{4, 200}, {8, 200}, {9, 200}, {5, -400}, {10, -400}, {11, -400}});
  for (const char* point : {"2.2", "2.6", "2.7"}) {
    EXPECT_NEAR(moved_y(upper, point), -200.0f * mns, 1e-4f * 200.0f * mns) << point;
  }
  // Summed, 52 = 57 = 58 = -300 moved 8.7 / 8.8 by 422.
  const Mesh outer = deformed({{52, -300}, {57, -300}, {58, -300}});
  for (const char* point : {"8.2", "8.7", "8.8"}) {
    EXPECT_NEAR(moved_y(outer, point), -300.0f * mns, 1e-4f * 300.0f * mns) << point;
  }
}

TEST(Blending, JawAndLipsTogetherEachKeepTheirOwnValue) {
  // Greta's open_mouth: FAP 5 = -763, 10 / 11 = -850, open_jaw 220.
  const float mns = face().fapu().mns;
  const Mesh mesh = deformed({{3, 220}, {5, -763}, {10, -850}, {11, -850}});
  EXPECT_NEAR(moved_y(mesh, "2.1"), -220.0f * mns, 1e-4f);
  EXPECT_NEAR(moved_y(mesh, "2.3"), -763.0f * mns, 1e-4f);
  EXPECT_NEAR(moved_y(mesh, "2.8"), -850.0f * mns, 1e-4f);
  EXPECT_NEAR(moved_y(mesh, "2.9"), -850.0f * mns, 1e-4f);
}

TEST(Blending, AFapThatIsNotSentLeavesItsPointToFollow) {
  // open_jaw alone: the lower lip, whose FAPs are absent, goes with the chin; sent as 0,
  // it stays (the standard: open_jaw does not affect the mouth opening).
  EXPECT_LT(moved_y(deformed({{3, 400}}), "2.3"), -0.5f * 400.0f * face().fapu().mns);
  EXPECT_NEAR(moved_y(deformed({{3, 400}, {5, 0}}), "2.3"), 0.0f, 1e-6f);
}

TEST(Blending, LipsPressInsteadOfCrossing) {
  const auto pairs = slit_pairs();
  ASSERT_GT(pairs.size(), 10u);
  const std::vector<std::vector<std::pair<int, double>>> cases = {
      {{5, 200}, {10, 200}, {11, 200}},
      {{5, 1860}, {10, 1860}, {11, 1860}},
      {{52, 600}, {57, 600}, {58, 600}},
      {{4, 500}, {8, 500}, {9, 500}},
      {{4, 600}, {5, 1860}},
      {{3, -1000}},
      {{12, -600}, {13, 600}, {5, 900}},
  };
  for (const auto& faps : cases) {
    const Mesh mesh = deformed(faps);
    for (const auto& [upper, lower] : pairs) {
      EXPECT_LE(mesh.positions[lower].y(), mesh.positions[upper].y() + 1e-6f)
          << "FAP " << faps.front().first << " = " << faps.front().second;
    }
  }
  // Pressing: the lower lip pushed up by 400 and the upper lip down by 200 meet at +100.
  const Mesh press = deformed({{5, 400}, {4, 200}});
  EXPECT_NEAR(moved_y(press, "2.2"), 100.0f * face().fapu().mns, 1e-5f);
  EXPECT_NEAR(moved_y(press, "2.3"), 100.0f * face().fapu().mns, 1e-5f);
}

TEST(Blending, SkinBelowTheLowerLipDoesNotFoldOverIt) {
  // The lower lip far down: the chin's skin stays below the inner lip at every column.
  const Mesh mesh = deformed({{5, -1860}, {10, -1860}, {11, -1860}});
  const float lip = mesh.positions[face().feature_vertices().at("2.3")].y();
  const float outer = mesh.positions[face().feature_vertices().at("8.2")].y();
  EXPECT_LT(outer, lip);
  EXPECT_LT(mesh.positions[face().feature_vertices().at("2.1")].y(), outer);
}

TEST(Blending, BrowsMeetAtTheMidlineWithoutACrease) {
  // 31 = +300, 32 = -300: across the midline the skin goes smoothly from one to the other.
  const Mesh mesh = deformed({{31, 300}, {32, -300}});
  const Mesh& neutral = face().neutral();
  const float y = face().feature_points().at("4.1").y();
  float left = 0, right = 0, middle = 1e9f;
  for (std::uint32_t v = 0; v < neutral.positions.size(); ++v) {
    const Eigen::Vector3f& p = neutral.positions[v];
    if (p.z() < 0 || std::abs(p.y() - y) > 0.02f) continue;
    const float d = mesh.positions[v].y() - p.y();
    if (std::abs(p.x()) < 0.01f) middle = std::min(middle, std::abs(d));
    if (std::abs(p.x() - 0.05f) < 0.015f) left = std::max(left, d);
    if (std::abs(p.x() + 0.05f) < 0.015f) right = std::min(right, d);
  }
  const float amount = 300.0f * face().fapu().ens;
  EXPECT_LT(middle, 0.1f * amount);  // the midline half way (0) between +amount and -amount
  EXPECT_GT(left, 0.5f * amount);
  EXPECT_LT(right, -0.5f * amount);
}

TEST(Unidirectional, NegativeValuesAreTakenAsZero) {
  for (const int fap : {3, 14, 41, 42, 47}) {
    const Mesh mesh = deformed({{fap, -500}});
    EXPECT_EQ(mesh.positions, face().neutral().positions) << "FAP " << fap;
  }
  FapFrame frame;
  frame.set(3, -1000);
  frame.set(5, -200);
  EXPECT_TRUE(clamp_unidirectional(frame));
  EXPECT_EQ(frame.get(3), 0.0);
  EXPECT_EQ(frame.get(5), -200.0);
  EXPECT_FALSE(clamp_unidirectional(frame));
}

TEST(Unidirectional, OneWarningPerTrack) {
  UnidirectionalWarning warning;
  FapFrame frame;
  frame.set(14, -10);
  EXPECT_EQ(warning.check(frame, "a.fap"),
            "a.fap: FAP 14 (thrust_jaw) is unidirectional; "
            "negative values are taken as 0");
  EXPECT_EQ(warning.check(frame, "a.fap"), "");
  frame.set(14, 10);
  EXPECT_EQ(warning.check(frame, "a.fap"), "");
}

}  // namespace
}  // namespace fapx

namespace fapx {
namespace {

TEST(MouthParts, TongueFapsShowThroughAnOpenMouthAndTheTongueStaysInside) {
  // With the mouth open, 43, 44, 46 and 47 each move tongue vertices that a front view sees
  // (in front of the teeth's back edge and inside the opening).
  const std::vector<std::pair<int, double>> open = {
      {3, 300}, {5, -450}, {10, -400}, {11, -400}, {4, -150}};
  Camera camera = face_camera(face());
  const float distance = (camera.eye - camera.target).norm();
  camera.target = face().feature_points().at("2.2");
  camera.eye = camera.target + Eigen::Vector3f(0.0f, 0.0f, distance);
  camera.vertical_fov_degrees /= 3.0f;
  RenderOptions options;
  options.width = options.height = 96;
  const Image base = render(deformed(open), camera, options);
  for (const int fap : {43, 44, 46, 47}) {
    auto faps = open;
    faps.push_back({fap, fap == 47 ? 30000 : 300});
    const Image image = render(deformed(faps), camera, options);
    long changed = 0;
    for (size_t i = 0; i < image.rgba.size(); ++i) changed += image.rgba[i] != base.rgba[i];
    EXPECT_GT(changed, 20) << "FAP " << fap << " changes no pixel of an open mouth";
  }
  // Sideways at the end of its range, the tongue stays within the teeth's width.
  const Mesh side = deformed({{43, -1080}});
  const std::uint32_t tip = face().feature_vertices().at("6.1");
  EXPECT_LE(std::abs(side.positions[tip].x()), 0.2f + 1e-6f);
}

TEST(MouthParts, TheTongueStopsAtClosedLipsAndThrustsThroughOpenOnes) {
  // Before: thrust_tongue_tip from +200 pushed the tongue out through closed lips.
  const std::uint32_t tip = face().feature_vertices().at("6.1");
  const std::uint32_t lower_lip = face().feature_vertices().at("2.3");
  const Mesh closed = deformed({{45, 1080}});
  EXPECT_GT(closed.positions[tip].z(), face().neutral().positions[tip].z());
  EXPECT_LT(closed.positions[tip].z(), closed.positions[lower_lip].z());
  // Through open lips the tip comes out of the mouth, as far as the opening lets it
  // (kThroughOpening x its half height): here more than half of value x MW, not all of it.
  const Mesh open = deformed({{3, 1000}, {5, -600}, {4, -300}, {44, 300}, {45, 1080}});
  const float forward = open.positions[tip].z() - face().neutral().positions[tip].z();
  EXPECT_GT(forward, 0.5f * 1080.0f * face().fapu().mw);
  EXPECT_LT(forward, 1080.0f * face().fapu().mw);
  EXPECT_GT(open.positions[tip].z(), open.positions[lower_lip].z());
}

}  // namespace
}  // namespace fapx

// The default face: a head sculpted by code (no model file), with separate eyeballs, eyelid
// shells, brows, ears, teeth, tongue and mouth cavity, and the FAP deformation of
// spec/face.md. Model units: the head is about 2 units tall, chin to crown, like CANDIDE-3,
// so one camera frames both. +x is the character's left, +y up, +z towards the viewer.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "player/face/mesh_face.h"

namespace fapx {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float smoothstep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}
float gauss(float dx, float dy, float sx, float sy) {
  return std::exp(-0.5f * (dx * dx / (sx * sx) + dy * dy / (sy * sy)));
}
float radians(float degrees) { return degrees * kPi / 180.0f; }

// ---- Proportions (model units). The FAPU follow from these through the feature points.
constexpr float kMouthY = -0.46f;          // the line where the lips meet
constexpr float kMouthHalfWidth = 0.235f;  // inner lip corners at about +-this x
constexpr float kEyeX = 0.30f;
constexpr float kEyeY = 0.16f;
constexpr float kEyeRadius = 0.115f;
constexpr float kIrisRadius = 0.046f;
constexpr float kPupilRadius = 0.017f;
constexpr float kUpperLidRadius = 1.075f * kEyeRadius;  // upper lid in front of the lower
constexpr float kLowerLidRadius = 1.05f * kEyeRadius;
constexpr float kUpperLidEdge = 23.0f;   // degrees above the eye's equator, neutral
constexpr float kLowerLidEdge = -24.0f;  // degrees
constexpr float kUpperLidTop = 88.0f;
constexpr float kLowerLidBottom = -88.0f;
const Eigen::Vector3f kHeadCentre(0.0f, 0.05f, -0.15f);
const Eigen::Vector3f kHeadAxes(0.76f, 1.05f, 0.80f);
const Eigen::Vector3f kSpineTop(0.0f, -0.62f, -0.22f);  // 7.1, the head rotation pivot

// Colours, linear RGB.
const Eigen::Vector3f kSkin(0.78f, 0.50f, 0.36f);
const Eigen::Vector3f kLip(0.58f, 0.22f, 0.20f);
const Eigen::Vector3f kLipLine(0.30f, 0.08f, 0.07f);
const Eigen::Vector3f kHair(0.06f, 0.035f, 0.02f);
const Eigen::Vector3f kBrowColour(0.07f, 0.04f, 0.025f);
const Eigen::Vector3f kSclera(0.90f, 0.88f, 0.84f);
const Eigen::Vector3f kIris(0.28f, 0.16f, 0.07f);
const Eigen::Vector3f kLimbus(0.10f, 0.06f, 0.03f);
const Eigen::Vector3f kPupil(0.015f, 0.012f, 0.01f);
const Eigen::Vector3f kLash(0.08f, 0.05f, 0.04f);
const Eigen::Vector3f kTeeth(0.86f, 0.83f, 0.74f);
const Eigen::Vector3f kTongueColour(0.70f, 0.28f, 0.27f);
const Eigen::Vector3f kCavityColour(0.10f, 0.02f, 0.025f);

enum class Part : std::uint8_t {
  kHead,
  kNeck,
  kEyeball,
  kUpperLid,
  kLowerLid,
  kBrow,
  kEar,
  kUpperTeeth,
  kLowerTeeth,
  kTongue,
  kCavity,
};
// Which side of the mouth slit a vertex belongs to: lip FAPs move only their own side,
// so the upper lip never drags the lower lip.
enum class Side : std::uint8_t { kBoth, kUpper, kLower };

// ---- The head surface: a deformed ellipsoid, and on its front a relief z(x, y).
float jaw_width_scale(float y) {
  const float t = std::clamp((-0.05f - y) / 0.85f, 0.0f, 1.0f);
  return 1.0f - 0.22f * std::pow(t, 1.3f);
}

float face_relief(float x, float y) {
  float z = 0.0f;
  for (const float s : {1.0f, -1.0f}) {
    z -= 0.19f * gauss(x - s * kEyeX, y - 0.15f, 0.115f, 0.085f);    // eye sockets
    z += 0.085f * gauss(x - s * 0.085f, y + 0.235f, 0.04f, 0.035f);  // nose wings
    z += 0.06f * gauss(x - s * 0.33f, y + 0.08f, 0.12f, 0.10f);      // cheekbones
  }
  z += 0.045f * std::exp(-0.5f * (y - 0.31f) * (y - 0.31f) / (0.05f * 0.05f)) *
       std::exp(-0.5f * x * x / (0.38f * 0.38f));  // brow ridge
  // Nose: a ridge that grows from the bridge to the tip and ends under the tip.
  const float t = std::clamp((0.25f - y) / 0.45f, 0.0f, 1.0f);
  const float width = 0.04f + 0.04f * t;
  z += (0.03f + 0.16f * t * t) * smoothstep(-0.285f, -0.2f, y) *
       (1.0f - smoothstep(0.2f, 0.3f, y)) * std::exp(-0.5f * x * x / (width * width));
  z += 0.04f * gauss(x, y + 0.19f, 0.05f, 0.045f);              // rounded tip
  z += 0.06f * gauss(x, y + 0.48f, 0.22f, 0.16f);               // muzzle
  z += 0.030f * gauss(x, y - kMouthY - 0.028f, 0.16f, 0.025f);  // upper lip
  z += 0.045f * gauss(x, y - kMouthY + 0.035f, 0.14f, 0.030f);  // lower lip
  z -= 0.025f * gauss(x, y - kMouthY + 0.11f, 0.14f, 0.030f);   // groove under the lip
  z += 0.04f * gauss(x, y + 0.74f, 0.13f, 0.08f);               // chin
  z -= 0.006f * std::exp(-0.5f * x * x / (0.012f * 0.012f)) *   // philtrum
       smoothstep(kMouthY + 0.05f, kMouthY + 0.07f, y) * (1.0f - smoothstep(-0.30f, -0.28f, y));
  return z;
}

// The relief applies to the front of the head only.
float front_weight(float cos_phi) { return smoothstep(0.2f, 0.7f, cos_phi); }

Eigen::Vector3f head_point(float theta, float phi) {
  const float y = kHeadCentre.y() + kHeadAxes.y() * std::cos(theta);
  const float x = kHeadAxes.x() * jaw_width_scale(y) * std::sin(theta) * std::sin(phi);
  // The front of the lower head reaches further forward, so jaw and chin stand upright.
  const float cos_phi = std::cos(phi);
  const float depth =
      kHeadAxes.z() + (cos_phi > 0.0f ? 0.42f * smoothstep(-0.35f, -0.85f, y) : 0.0f);
  float z = kHeadCentre.z() + depth * std::sin(theta) * cos_phi;
  z += face_relief(x, y) * front_weight(cos_phi);
  return {x, y, z};
}

// The front skin at (x, y): y fixes theta, then x fixes phi (the relief moves only z).
float skin_z(float x, float y) {
  const float theta = std::acos(std::clamp((y - kHeadCentre.y()) / kHeadAxes.y(), -1.0f, 1.0f));
  const float half_width = kHeadAxes.x() * jaw_width_scale(y) * std::sin(theta);
  const float sin_phi = std::clamp(x / half_width, -1.0f, 1.0f);
  return head_point(theta, std::asin(sin_phi)).z();
}

// Vermilion heights above and below the mouth line, at x (0 outside the lips).
float upper_lip_height(float x) {
  const float u = std::abs(x) / (kMouthHalfWidth + 0.01f);
  if (u >= 1.0f) return 0.0f;
  const float bow = 0.010f * std::exp(-0.5f * x * x / (0.025f * 0.025f));  // Cupid's bow dip
  return 0.055f * std::pow(1.0f - u * u, 0.6f) - bow;
}
float lower_lip_height(float x) {
  const float u = std::abs(x) / (kMouthHalfWidth + 0.005f);
  if (u >= 1.0f) return 0.0f;
  return 0.068f * std::pow(1.0f - u * u, 0.7f);
}

// The brows: from |x| = kBrowInner (4.1 / 4.2) over the middle (4.3 / 4.4) to kBrowOuter
// (4.5 / 4.6); t = 0..1 along the brow.
constexpr float kBrowInner = 0.09f;
constexpr float kBrowOuter = 0.45f;
float brow_curve_y(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return 0.325f + 0.055f * std::sin(kPi * std::pow(t, 0.75f)) - 0.03f * t;
}

float raised_cosine(float d) { return d >= 1.0f ? 0.0f : 0.5f * (std::cos(kPi * d) + 1.0f); }

// Weight of brow point k (0 inner, 1 middle, 2 outer) at distance a along the brow's side
// (|x| on that side): smooth hats that sum to 1 between the points, so raising all three
// by one value lifts the brow without a ripple; beyond the ends they fade out.
float brow_hat(int k, float a) {
  const float half = 0.5f * (kBrowOuter - kBrowInner);
  const float d = a - (kBrowInner + half * static_cast<float>(k));
  if (k == 0 && d < 0.0f) {
    // Across the midline the two inner points share the skin: 1/2 + sin/2 from one inner
    // point to the other, so the two sides' weights sum to 1 there and the brows meet
    // without a crease whatever their values.
    const float u = std::clamp(a / kBrowInner, -1.0f, 1.0f);
    return 0.5f + 0.5f * std::sin(0.5f * kPi * u);
  }
  if (k == 2 && d > 0.0f) return raised_cosine(d / 0.12f);
  return raised_cosine(std::abs(d) / half);
}

Eigen::Vector3f mix(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float t) {
  return a + (b - a) * t;
}

// Hair: 0..1 above a hairline that is high on the forehead, comes down at the temples and
// is low at the back.
float hair_amount(const Eigen::Vector3f& p) {
  const float back = smoothstep(0.15f, -0.35f, p.z());
  const float u = p.x() / 0.5f;
  const float front_line = 0.66f - 0.04f * u * u;
  const float hairline = front_line + (-0.15f - front_line) * back;
  const float soft = 0.012f + 0.1f * back;  // the coarse back of the grid needs a wider blend
  return smoothstep(hairline - soft, hairline + soft, p.y());
}

Eigen::Vector3f head_colour(const Eigen::Vector3f& p) {
  Eigen::Vector3f c = kSkin;
  // A little blush on the cheeks and the nose tip.
  float blush = 0.0f;
  for (const float s : {1.0f, -1.0f}) blush += gauss(p.x() - s * 0.34f, p.y() + 0.2f, 0.1f, 0.08f);
  blush += 0.6f * gauss(p.x(), p.y() + 0.19f, 0.05f, 0.05f);
  c = mix(c, Eigen::Vector3f(0.80f, 0.40f, 0.32f), 0.35f * std::min(blush, 1.0f));
  // Lips: the vermilion bands above and below the mouth line, soft at their border.
  if (p.z() > 0.0f) {
    const float up = upper_lip_height(p.x());
    const float down = lower_lip_height(p.x());
    const float dy = p.y() - kMouthY;
    float lip = 0.0f;
    if (dy >= 0.0f && up > 0.0f) lip = 1.0f - smoothstep(up - 0.006f, up + 0.006f, dy);
    if (dy < 0.0f && down > 0.0f) lip = 1.0f - smoothstep(down - 0.006f, down + 0.006f, -dy);
    c = mix(c, kLip, lip);
    // Nostrils: dark under the nose wings.
    for (const float s : {1.0f, -1.0f}) {
      c = mix(c, Eigen::Vector3f(0.15f, 0.06f, 0.05f),
              0.9f * gauss(p.x() - s * 0.045f, p.y() + 0.272f, 0.018f, 0.008f));
    }
  }
  c = mix(c, kHair, hair_amount(p));
  return c;
}

// ---- Building the mesh, with per-vertex part and side labels.
struct Builder {
  Mesh mesh;
  std::vector<Part> part;
  std::vector<Side> side;

  std::uint32_t vertex(const Eigen::Vector3f& p, const Eigen::Vector3f& colour, Part which,
                       Side s = Side::kBoth) {
    mesh.positions.push_back(p);
    mesh.colors.push_back(colour);
    part.push_back(which);
    side.push_back(s);
    return static_cast<std::uint32_t>(mesh.positions.size() - 1);
  }
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    mesh.triangles.push_back({a, b, c});
  }
  // a..d around a quad: (i,j), (i+1,j), (i+1,j+1), (i,j+1), with d(i) x d(j) outward.
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t d, std::uint32_t c) {
    triangle(a, b, c);
    triangle(b, d, c);
  }
  // An open grid[i][j] patch; with wrap_j the last column joins the first.
  void patch(const std::vector<std::vector<std::uint32_t>>& grid, bool wrap_j, bool flip) {
    for (size_t i = 0; i + 1 < grid.size(); ++i) {
      const size_t columns = grid[i].size();
      for (size_t j = 0; j < (wrap_j ? columns : columns - 1); ++j) {
        const size_t k = (j + 1) % columns;
        if (flip) {
          quad(grid[i][j], grid[i][k], grid[i + 1][k], grid[i + 1][j]);
        } else {
          quad(grid[i][j], grid[i + 1][j], grid[i + 1][k], grid[i][k]);
        }
      }
    }
  }
  // Fans closing a wrapped grid: first_pole before row 0, last_pole after the last row.
  void poles(const std::vector<std::vector<std::uint32_t>>& grid, std::uint32_t first_pole,
             std::uint32_t last_pole, bool flip) {
    const auto& first = grid.front();
    const auto& last = grid.back();
    for (size_t j = 0; j < first.size(); ++j) {
      const size_t k = (j + 1) % first.size();
      if (flip) {
        triangle(first[k], first[j], first_pole);
        triangle(last[k], last_pole, last[j]);
      } else {
        triangle(first[j], first[k], first_pole);
        triangle(last[j], last_pole, last[k]);
      }
    }
  }
};

// An ellipsoid lat-long surface around centre: local pole along local +y, then rotated.
std::vector<std::vector<std::uint32_t>> add_ellipsoid(Builder& b, const Eigen::Vector3f& centre,
                                                      const Eigen::Vector3f& radii,
                                                      const Eigen::Matrix3f& rotation, int rings,
                                                      int columns, Part part,
                                                      const Eigen::Vector3f& colour,
                                                      Side side = Side::kBoth) {
  const auto at = [&](float theta, float phi) {
    const Eigen::Vector3f local(radii.x() * std::sin(theta) * std::sin(phi),
                                radii.y() * std::cos(theta),
                                radii.z() * std::sin(theta) * std::cos(phi));
    return Eigen::Vector3f(centre + rotation * local);
  };
  std::vector<std::vector<std::uint32_t>> grid(static_cast<size_t>(rings));
  for (int i = 0; i < rings; ++i) {
    const float theta = kPi * static_cast<float>(i + 1) / static_cast<float>(rings + 1);
    for (int j = 0; j < columns; ++j) {
      const float phi = 2.0f * kPi * static_cast<float>(j) / static_cast<float>(columns);
      grid[static_cast<size_t>(i)].push_back(b.vertex(at(theta, phi), colour, part, side));
    }
  }
  const std::uint32_t top = b.vertex(at(0.0f, 0.0f), colour, part, side);
  const std::uint32_t bottom = b.vertex(at(kPi, 0.0f), colour, part, side);
  const bool mirrored = rotation.determinant() < 0.0f;
  b.patch(grid, true, mirrored);
  b.poles(grid, top, bottom, mirrored);
  return grid;
}

// Polar angles from 0 to pi, denser where density() is larger, with `through` exactly on
// one of them (the mouth row).
std::vector<float> head_rows(int rows_above, int rows_below, float through) {
  const auto density = [](float theta) {
    const float y = kHeadCentre.y() + kHeadAxes.y() * std::cos(theta);
    const float face = smoothstep(-0.98f, -0.85f, y) * (1.0f - smoothstep(0.45f, 0.65f, y));
    const float mouth = std::exp(-0.5f * (y - kMouthY) * (y - kMouthY) / (0.07f * 0.07f));
    return 1.0f + 1.8f * face + 2.0f * mouth;
  };
  const auto spread = [&](float from, float to, int count, std::vector<float>& out) {
    constexpr int kSteps = 2000;
    std::vector<float> cumulative(kSteps + 1, 0.0f);
    for (int s = 1; s <= kSteps; ++s) {
      const float theta = from + (to - from) * (static_cast<float>(s) - 0.5f) / kSteps;
      cumulative[static_cast<size_t>(s)] = cumulative[static_cast<size_t>(s - 1)] + density(theta);
    }
    for (int k = 1; k <= count; ++k) {
      const float target = cumulative.back() * static_cast<float>(k) / static_cast<float>(count);
      const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), target);
      const float s = static_cast<float>(it - cumulative.begin());
      out.push_back(from + (to - from) * s / kSteps);
    }
  };
  std::vector<float> thetas;
  spread(0.0f, through, rows_above, thetas);  // ends exactly at `through`
  thetas.back() = through;
  spread(through, kPi, rows_below, thetas);
  thetas.pop_back();  // the south pole is added separately
  return thetas;
}

// Azimuths around the head, phi = 0 facing the viewer, denser at the front.
std::vector<float> head_columns(int count) {
  std::vector<float> phis;
  constexpr float kFrontDensity = 0.5f;  // slope of the mapping at the front
  for (int j = 0; j < count; ++j) {
    const float u = -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(count);
    phis.push_back(kPi * u * (kFrontDensity + (1.0f - kFrontDensity) * u * u));
  }
  return phis;
}

class DefaultFace final : public MeshFace {
 public:
  DefaultFace();
  void deform(const FapFrame& frame, Mesh& out) const override;

 private:
  struct Eye {
    Eigen::Vector3f centre;
    int yaw_fap, pitch_fap, dilate_fap;
    std::vector<std::uint32_t> vertices;  // the iris and pupil rings, which dilation moves
    std::vector<int> ring;                // ring index per vertex (-1: front pole)
    std::vector<float> cos_azimuth, sin_azimuth;
    std::vector<std::uint32_t> all;  // every vertex of the eyeball
  };
  struct Lid {
    Eigen::Vector3f centre;
    float radius;
    float edge_degrees, far_degrees;  // edge row and the row that stays put
    int fap;
    float sign;  // +1: a positive FAP lowers the edge (upper lid), -1: raises it
    std::vector<std::uint32_t> vertices;
    std::vector<float> row_fraction;  // 0 at the edge, 1 at the far row
    std::vector<float> cos_lambda, sin_lambda;
    std::uint32_t edge_middle = 0;  // the edge vertex at lambda = 0: 3.1 .. 3.4
  };

  void build();
  void build_head();
  void build_eye(float side);
  void build_brow(float side);
  void build_ear(float side);
  void build_mouth_parts();
  void build_neck();
  void label_feature_points();
  void build_units();
  void add_falloff(int fap, const std::string& point, const Eigen::Vector3f& radii,
                   const Eigen::Vector3f& axis, std::initializer_list<Part> parts, Side side);
  std::uint32_t nearest(Part part, Side side, float x, float y, bool front) const;
  std::vector<float> eye_ring_angles(float pupil_radius) const;
  void deform_eye(const Eye& eye, const FapFrame& frame, std::vector<Eigen::Vector3f>& out) const;
  void deform_lid(const Lid& lid, const FapFrame& frame, std::vector<Eigen::Vector3f>& out) const;

  Builder b_;
  std::vector<Eye> eyes_;
  std::vector<Lid> lids_;
  std::vector<std::uint32_t> rigid_head_;  // vertices that turn fully with the head
  std::vector<std::uint32_t> neck_;        // vertices that turn partly
  std::vector<float> neck_weight_;
  // Head grid bookkeeping for the feature points.
  std::vector<std::vector<std::uint32_t>> head_grid_;
  std::vector<std::uint32_t> lower_slit_;  // lower-lip copies of the mouth row, by column
  size_t mouth_row_ = 0;
  size_t front_column_ = 0;
  size_t left_corner_ = 0, right_corner_ = 0;  // columns of the inner lip corners
  std::map<std::string, std::uint32_t> brow_points_, ear_points_, tongue_points_;
  float lower_jaw_weight_ = 0.0f;  // how much of the chin's motion the teeth and tongue follow
  BlendedUnits blended_;           // the falloff FAPs, blended (spec/face.md)
  // Lip contact: per column of the mouth slit, the two copies of the mouth row and the
  // skin rows above and below it with their neutral heights from the mouth line.
  struct LipColumn {
    std::uint32_t upper = 0, lower = 0;
    std::vector<std::pair<std::uint32_t, float>> above, below;
  };
  std::vector<LipColumn> lip_columns_;
  std::vector<float> lip_column_x_;                      // each column's neutral x, increasing
  std::vector<std::pair<std::uint32_t, float>> cavity_;  // vertex, its lower-lip share
  std::vector<std::uint32_t> tongue_;                    // the tongue's vertices
  // The teeth arcs (upper, lower): the cylinder's axis z and radius, and one vertex of the
  // arc (whose motion the arc shares: the lower teeth go with the jaw).
  struct Teeth {
    float axis_z = 0.0f, radius = 0.0f;
    std::uint32_t sample = 0;
    std::vector<std::uint32_t> vertices;
  };
  std::array<Teeth, 2> teeth_;
  void build_lip_columns();
  void resolve_lips(std::vector<Eigen::Vector3f>& positions) const;
};

DefaultFace::DefaultFace() { build(); }

void DefaultFace::build() {
  build_head();
  build_eye(1.0f);
  build_eye(-1.0f);
  build_brow(1.0f);
  build_brow(-1.0f);
  build_ear(1.0f);
  build_ear(-1.0f);
  build_mouth_parts();
  build_neck();
  neutral_ = b_.mesh;
  neutral_.specular = 0.15f;
  recompute_normals(neutral_);
  label_feature_points();
  fapu_ = compute_fapu(feature_points_, "default face");
  blended_.resize(neutral_.positions.size());
  build_units();
  blended_.finish();
  build_lip_columns();
  for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
    if (b_.part[v] == Part::kNeck) continue;
    rigid_head_.push_back(v);
  }
  b_ = Builder{};  // the labels served the construction; neutral_ holds the mesh
}

void DefaultFace::build_head() {
  const float mouth_theta = std::acos((kMouthY - kHeadCentre.y()) / kHeadAxes.y());
  const std::vector<float> thetas = head_rows(36, 20, mouth_theta);
  const std::vector<float> phis = head_columns(88);
  front_column_ = phis.size() / 2;  // phi == 0
  head_grid_.assign(thetas.size(), {});
  for (size_t i = 0; i < thetas.size(); ++i) {
    if (thetas[i] == mouth_theta) mouth_row_ = i;
    for (const float phi : phis) {
      Eigen::Vector3f p = head_point(thetas[i], phi);
      // The hair stands a little off the scalp, so its edge catches the light.
      p += (p - kHeadCentre).normalized() * (0.03f * hair_amount(p));
      const Side side = p.y() > kMouthY + 1e-6f   ? Side::kUpper
                        : p.y() < kMouthY - 1e-6f ? Side::kLower
                                                  : Side::kBoth;
      head_grid_[i].push_back(b_.vertex(p, head_colour(p), Part::kHead, side));
    }
  }
  // The mouth slit: between the inner lip corners the mouth row is doubled, the original
  // vertices for the upper lip and copies for the lower lip, so the lips can part.
  const auto& row = head_grid_[mouth_row_];
  left_corner_ = front_column_;
  while (b_.mesh.positions[row[left_corner_ + 1]].x() <= kMouthHalfWidth) ++left_corner_;
  right_corner_ = front_column_;
  while (b_.mesh.positions[row[right_corner_ - 1]].x() >= -kMouthHalfWidth) --right_corner_;
  lower_slit_.assign(phis.size(), 0);
  for (size_t j = right_corner_ + 1; j < left_corner_; ++j) {
    b_.side[row[j]] = Side::kUpper;
    b_.mesh.colors[row[j]] = kLipLine;
    const Eigen::Vector3f p = b_.mesh.positions[row[j]];
    lower_slit_[j] = b_.vertex(p, kLipLine, Part::kHead, Side::kLower);
  }
  const size_t columns = phis.size();
  for (size_t i = 0; i + 1 < thetas.size(); ++i) {
    for (size_t j = 0; j < columns; ++j) {
      const size_t k = (j + 1) % columns;
      const auto top = [&](size_t column) {
        return i == mouth_row_ && lower_slit_[column] != 0 ? lower_slit_[column]
                                                           : head_grid_[i][column];
      };
      b_.quad(top(j), head_grid_[i + 1][j], head_grid_[i + 1][k], top(k));
    }
  }
  const Eigen::Vector3f crown = head_point(0.0f, 0.0f);
  const Eigen::Vector3f under = head_point(kPi, 0.0f);
  const std::uint32_t north = b_.vertex(crown, head_colour(crown), Part::kHead, Side::kUpper);
  const std::uint32_t south = b_.vertex(under, head_colour(under), Part::kHead, Side::kLower);
  b_.poles(head_grid_, north, south, false);
}

std::vector<float> DefaultFace::eye_ring_angles(float pupil_radius) const {
  const float pupil = std::asin(pupil_radius / kEyeRadius);
  const float iris = std::asin(kIrisRadius / kEyeRadius);
  const float step = radians(0.8f);
  return {
      0.5f * pupil,   pupil,           pupil + step,    0.5f * (pupil + iris), iris - 1.5f * step,
      iris,           iris + step,     radians(34.0f),  radians(48.0f),        radians(64.0f),
      radians(82.0f), radians(100.0f), radians(122.0f), radians(146.0f),       radians(166.0f)};
}

void DefaultFace::build_eye(float side) {
  Eye eye;
  const float x = side * kEyeX;
  // The eyeball's front sits a little behind the surrounding brow and cheek.
  const float front = skin_z(x, kEyeY) + 0.19f * gauss(0, 0.01f, 0.115f, 0.085f) - 0.06f;
  eye.centre = Eigen::Vector3f(x, kEyeY, front - kEyeRadius);
  eye.yaw_fap = side > 0 ? 23 : 24;
  eye.pitch_fap = side > 0 ? 25 : 26;
  eye.dilate_fap = side > 0 ? 29 : 30;
  const std::vector<float> rings = eye_ring_angles(kPupilRadius);
  constexpr int kColumns = 24;
  const auto colour = [&](size_t ring) {
    if (ring <= 1) return kPupil;
    if (ring <= 3) return kIris;
    if (ring == 4) return Eigen::Vector3f(0.6f * kIris + 0.4f * kLimbus);
    if (ring == 5) return kLimbus;
    return kSclera;
  };
  const std::uint32_t pole =
      b_.vertex(eye.centre + Eigen::Vector3f(0, 0, kEyeRadius), kPupil, Part::kEyeball);
  eye.vertices.push_back(pole);
  eye.ring.push_back(-1);
  eye.cos_azimuth.push_back(1.0f);
  eye.sin_azimuth.push_back(0.0f);
  std::vector<std::vector<std::uint32_t>> grid(rings.size());
  for (size_t r = 0; r < rings.size(); ++r) {
    for (int j = 0; j < kColumns; ++j) {
      const float psi = 2.0f * kPi * static_cast<float>(j) / kColumns;
      const Eigen::Vector3f local(std::sin(rings[r]) * std::cos(psi),
                                  std::sin(rings[r]) * std::sin(psi), std::cos(rings[r]));
      const std::uint32_t v = b_.vertex(eye.centre + kEyeRadius * local, colour(r), Part::kEyeball);
      grid[r].push_back(v);
      if (r <= 6) {
        eye.vertices.push_back(v);
        eye.ring.push_back(static_cast<int>(r));
        eye.cos_azimuth.push_back(std::cos(psi));
        eye.sin_azimuth.push_back(std::sin(psi));
      }
    }
  }
  const std::uint32_t back =
      b_.vertex(eye.centre - Eigen::Vector3f(0, 0, kEyeRadius), kSclera, Part::kEyeball);
  b_.patch(grid, true, false);
  b_.poles(grid, pole, back, false);
  for (std::uint32_t v = pole; v <= back; ++v) eye.all.push_back(v);
  eyes_.push_back(eye);

  // Eyelids: spherical shells around the eyeball, upper in front of lower.
  for (const bool upper : {true, false}) {
    Lid lid;
    lid.centre = eye.centre;
    lid.radius = upper ? kUpperLidRadius : kLowerLidRadius;
    lid.edge_degrees = upper ? kUpperLidEdge : kLowerLidEdge;
    lid.far_degrees = upper ? kUpperLidTop : kLowerLidBottom;
    lid.fap = upper ? (side > 0 ? 19 : 20) : (side > 0 ? 21 : 22);
    lid.sign = upper ? 1.0f : -1.0f;
    constexpr int kRows = 9;
    constexpr int kLambdas = 17;  // odd: one column at lambda = 0 carries 3.1 .. 3.4
    std::vector<std::vector<std::uint32_t>> lid_grid(kLambdas);
    for (int i = 0; i < kLambdas; ++i) {
      const float lambda = radians(-80.0f + 160.0f * static_cast<float>(i) / (kLambdas - 1));
      for (int r = 0; r < kRows; ++r) {
        const float f = static_cast<float>(r) / (kRows - 1);
        const float alpha = radians(lid.edge_degrees + f * (lid.far_degrees - lid.edge_degrees));
        const Eigen::Vector3f p =
            lid.centre + lid.radius * Eigen::Vector3f(std::cos(alpha) * std::sin(lambda),
                                                      std::sin(alpha),
                                                      std::cos(alpha) * std::cos(lambda));
        const Eigen::Vector3f c = r == 0 ? (upper ? kLash : mix(kSkin, kLip, 0.3f))
                                  : r == 1 && upper
                                      ? mix(kSkin, kLash, 0.4f)
                                      : mix(kSkin, Eigen::Vector3f(0.7f, 0.42f, 0.32f), 0.3f);
        const std::uint32_t v = b_.vertex(p, c, upper ? Part::kUpperLid : Part::kLowerLid);
        if (r == 0 && i == kLambdas / 2) lid.edge_middle = v;
        lid_grid[static_cast<size_t>(i)].push_back(v);
        lid.vertices.push_back(v);
        lid.row_fraction.push_back(f);
        lid.cos_lambda.push_back(std::cos(lambda));
        lid.sin_lambda.push_back(std::sin(lambda));
      }
    }
    // d(lambda) x d(alpha) points outward; the lower lid's alpha runs downward.
    b_.patch(lid_grid, false, !upper);
    lids_.push_back(lid);
  }
}

void DefaultFace::build_brow(float side) {
  constexpr int kSegments = 14;
  constexpr int kRows = 3;
  std::vector<std::vector<std::uint32_t>> grid(kSegments + 1);
  for (int i = 0; i <= kSegments; ++i) {
    const float t = static_cast<float>(i) / kSegments;
    const float x = side * (kBrowInner + (kBrowOuter - kBrowInner) * t);
    const float centre_y = brow_curve_y(t);
    const float half_height = 0.022f * (1.0f - 0.55f * t * t) + 0.004f;
    for (int r = 0; r < kRows; ++r) {
      const float y = centre_y + half_height * (static_cast<float>(r) - 1.0f);
      const Eigen::Vector3f p(x, y, skin_z(x, y) + 0.007f);
      const std::uint32_t v = b_.vertex(p, kBrowColour, Part::kBrow, Side::kUpper);
      grid[static_cast<size_t>(i)].push_back(v);
      const std::string prefix = side > 0 ? "L" : "R";
      if (r == 1 && i == 0) brow_points_[prefix + "inner"] = v;
      if (r == 1 && i == kSegments / 2) brow_points_[prefix + "middle"] = v;
      if (r == 1 && i == kSegments) brow_points_[prefix + "outer"] = v;
    }
  }
  // d(t) x d(y) faces the viewer on the left brow; mirrored on the right.
  b_.patch(grid, false, side < 0);
}

void DefaultFace::build_ear(float side) {
  const Eigen::Vector3f centre(side * 0.765f, 0.06f, -0.10f);
  const Eigen::Matrix3f rotation =
      (Eigen::AngleAxisf(side * radians(-28.0f), Eigen::Vector3f::UnitY()) *
       Eigen::AngleAxisf(radians(-10.0f), Eigen::Vector3f::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3f ear_skin = mix(kSkin, Eigen::Vector3f(0.8f, 0.42f, 0.34f), 0.35f);
  const std::uint32_t first = static_cast<std::uint32_t>(b_.mesh.positions.size());
  const auto grid = add_ellipsoid(b_, centre, Eigen::Vector3f(0.05f, 0.20f, 0.12f), rotation, 10,
                                  16, Part::kEar, ear_skin, Side::kUpper);
  // The bowl of the ear: push the outer face inwards and darken it.
  const Eigen::Vector3f outward = rotation * Eigen::Vector3f(side, 0, 0);
  const Eigen::Vector3f up = rotation * Eigen::Vector3f::UnitY();
  const Eigen::Vector3f forward = rotation * Eigen::Vector3f::UnitZ();
  for (std::uint32_t v = first; v < b_.mesh.positions.size(); ++v) {
    const Eigen::Vector3f d = b_.mesh.positions[v] - centre;
    if (d.dot(outward) <= 0.0f) continue;
    const float bowl = gauss(d.dot(up) + 0.02f, d.dot(forward) + 0.005f, 0.085f, 0.05f);
    b_.mesh.positions[v] -= outward * (0.05f * bowl);
    b_.mesh.colors[v] = mix(ear_skin, Eigen::Vector3f(0.45f, 0.22f, 0.17f), 0.55f * bowl);
  }
  // 10.1 / 10.2 the top of the ear (the north pole), 10.3 / 10.4 its back edge.
  const std::string prefix = side > 0 ? "L" : "R";
  ear_points_[prefix + "top"] = static_cast<std::uint32_t>(b_.mesh.positions.size() - 2);
  std::uint32_t back = grid[grid.size() / 2][0];
  for (const std::uint32_t v : grid[grid.size() / 2]) {
    if (b_.mesh.positions[v].z() < b_.mesh.positions[back].z()) back = v;
  }
  ear_points_[prefix + "back"] = back;
}

void DefaultFace::build_mouth_parts() {
  // Everything in the mouth sits behind the shallowest skin around it.
  float lip_z = skin_z(0.0f, kMouthY);
  for (float y = kMouthY - 0.1f; y <= kMouthY + 0.05f; y += 0.005f) {
    lip_z = std::min(lip_z, skin_z(0.0f, y));
  }
  // Teeth: arcs of a vertical cylinder just behind the lips, facing out.
  for (const bool upper : {true, false}) {
    const float radius = upper ? 0.26f : 0.25f;
    const float axis_z = lip_z - 0.035f - radius;
    teeth_[upper ? 0 : 1] = {
        axis_z, radius, static_cast<std::uint32_t>(b_.mesh.positions.size()), {}};
    const float top = upper ? kMouthY + 0.06f : kMouthY - 0.016f;
    const float bottom = upper ? kMouthY - 0.012f : kMouthY - 0.075f;
    constexpr int kColumns = 25;
    constexpr int kRows = 4;
    std::vector<std::vector<std::uint32_t>> grid(kColumns);
    for (int i = 0; i < kColumns; ++i) {
      const float psi = radians(-42.0f + 84.0f * static_cast<float>(i) / (kColumns - 1));
      for (int r = 0; r < kRows; ++r) {
        const float y = bottom + (top - bottom) * static_cast<float>(r) / (kRows - 1);
        const Eigen::Vector3f p(radius * std::sin(psi), y, axis_z + radius * std::cos(psi));
        // Faint gaps between teeth, darker towards the back of the mouth.
        const float gap = std::pow(std::abs(std::cos(psi * 9.5f)), 16.0f);
        const Eigen::Vector3f c =
            mix(mix(kTeeth, Eigen::Vector3f(0.55f, 0.5f, 0.42f), 0.5f * gap), kCavityColour,
                smoothstep(radians(18.0f), radians(42.0f), std::abs(psi)));
        grid[static_cast<size_t>(i)].push_back(
            b_.vertex(p, c, upper ? Part::kUpperTeeth : Part::kLowerTeeth,
                      upper ? Side::kUpper : Side::kLower));
        teeth_[upper ? 0 : 1].vertices.push_back(grid[static_cast<size_t>(i)].back());
      }
    }
    b_.patch(grid, false, false);
  }
  // The mouth cavity: a dark bag turned inside out around the teeth and tongue. Its front
  // wall faces away from the viewer and is culled, so only its inner back and side walls
  // show, and only through the open lips, at any head pose; where it reaches beyond the
  // skin it faces away from the viewer there too.
  const size_t cavity_first = b_.mesh.triangles.size();
  add_ellipsoid(b_, Eigen::Vector3f(0.0f, kMouthY - 0.02f, lip_z - 0.2f),
                Eigen::Vector3f(0.29f, 0.2f, 0.25f), Eigen::Matrix3f::Identity(), 12, 24,
                Part::kCavity, kCavityColour);
  for (size_t t = cavity_first; t < b_.mesh.triangles.size(); ++t) {
    std::swap(b_.mesh.triangles[t][1], b_.mesh.triangles[t][2]);
  }
  // Wherever the bag would reach the skin, it stays a little behind it.
  for (std::uint32_t v = 0; v < b_.mesh.positions.size(); ++v) {
    if (b_.part[v] != Part::kCavity) continue;
    Eigen::Vector3f& p = b_.mesh.positions[v];
    p.z() = std::min(p.z(), skin_z(p.x(), p.y()) - 0.015f);
  }
  // The tongue: a flattened ellipsoid on the floor of the mouth, its tip at the front pole.
  const Eigen::Matrix3f pole_forward =
      Eigen::AngleAxisf(kPi / 2, Eigen::Vector3f::UnitX()).toRotationMatrix();
  const std::uint32_t first = static_cast<std::uint32_t>(b_.mesh.positions.size());
  add_ellipsoid(b_, Eigen::Vector3f(0.0f, kMouthY - 0.042f, lip_z - 0.175f),
                Eigen::Vector3f(0.12f, 0.13f, 0.035f), pole_forward, 10, 14, Part::kTongue,
                kTongueColour, Side::kLower);
  const std::uint32_t tip = static_cast<std::uint32_t>(b_.mesh.positions.size() - 2);
  tongue_points_["tip"] = tip;
  std::uint32_t top = first;
  for (std::uint32_t v = first; v < tip; ++v) {
    const Eigen::Vector3f& p = b_.mesh.positions[v];
    const Eigen::Vector3f& q = b_.mesh.positions[top];
    if (std::abs(p.x()) < 1e-4f && p.y() - 0.3f * std::abs(p.z() - (lip_z - 0.175f)) >
                                       q.y() - 0.3f * std::abs(q.z() - (lip_z - 0.175f))) {
      top = v;
    }
  }
  tongue_points_["top"] = top;
}

void DefaultFace::build_neck() {
  constexpr int kRows = 6;
  constexpr int kColumns = 24;
  std::vector<std::vector<std::uint32_t>> grid(kRows);
  for (int r = 0; r < kRows; ++r) {
    const float y = -0.45f - 1.05f * static_cast<float>(r) / (kRows - 1);
    for (int j = 0; j < kColumns; ++j) {
      const float phi = 2.0f * kPi * static_cast<float>(j) / kColumns;
      const Eigen::Vector3f p(0.41f * std::sin(phi), y, -0.22f + 0.35f * std::cos(phi));
      const std::uint32_t v = b_.vertex(p, kSkin, Part::kNeck, Side::kLower);
      grid[static_cast<size_t>(r)].push_back(v);
    }
  }
  // Rows run downward and phi counter-clockwise seen from above: (down) x (phi) is outward.
  b_.patch(grid, true, false);
}

std::uint32_t DefaultFace::nearest(Part part, Side side, float x, float y, bool front) const {
  std::uint32_t best = 0;
  float best_distance = 1e30f;
  for (std::uint32_t v = 0; v < b_.mesh.positions.size(); ++v) {
    if (b_.part[v] != part || (side != Side::kBoth && b_.side[v] != side)) continue;
    const Eigen::Vector3f& p = b_.mesh.positions[v];
    if (front && p.z() < 0.0f) continue;
    const float d = (p.x() - x) * (p.x() - x) + (p.y() - y) * (p.y() - y);
    if (d < best_distance) {
      best_distance = d;
      best = v;
    }
  }
  return best;
}

void DefaultFace::label_feature_points() {
  const auto& row = head_grid_[mouth_row_];
  const auto slit_column = [&](float x) {
    size_t best = front_column_;
    for (size_t j = right_corner_ + 1; j < left_corner_; ++j) {
      if (std::abs(neutral_.positions[row[j]].x() - x) <
          std::abs(neutral_.positions[row[best]].x() - x)) {
        best = j;
      }
    }
    return best;
  };
  const float corner_x = neutral_.positions[row[left_corner_]].x();
  auto& fv = feature_vertices_;
  // Inner lips (group 2): the two copies of the mouth row.
  fv["2.2"] = row[front_column_];
  fv["2.3"] = lower_slit_[front_column_];
  fv["2.4"] = row[left_corner_];
  fv["2.5"] = row[right_corner_];
  fv["2.6"] = row[slit_column(0.5f * corner_x)];
  fv["2.7"] = row[slit_column(-0.5f * corner_x)];
  fv["2.8"] = lower_slit_[slit_column(0.5f * corner_x)];
  fv["2.9"] = lower_slit_[slit_column(-0.5f * corner_x)];
  fv["2.1"] = nearest(Part::kHead, Side::kLower, 0.0f, -0.80f, true);
  fv["2.10"] = nearest(Part::kHead, Side::kLower, 0.0f, kMouthY - 0.15f, true);
  // Outer lips (group 8): the vermilion border, and the outer corners just outside.
  fv["8.1"] = nearest(Part::kHead, Side::kUpper, 0.0f, kMouthY + upper_lip_height(0.0f), true);
  fv["8.2"] = nearest(Part::kHead, Side::kLower, 0.0f, kMouthY - lower_lip_height(0.0f), true);
  fv["8.3"] = row[left_corner_ + 1];
  fv["8.4"] = row[right_corner_ - 1];
  const float half = 0.5f * corner_x;
  fv["8.5"] = nearest(Part::kHead, Side::kUpper, half, kMouthY + upper_lip_height(half), true);
  fv["8.6"] = nearest(Part::kHead, Side::kUpper, -half, kMouthY + upper_lip_height(half), true);
  fv["8.7"] = nearest(Part::kHead, Side::kLower, half, kMouthY - lower_lip_height(half), true);
  fv["8.8"] = nearest(Part::kHead, Side::kLower, -half, kMouthY - lower_lip_height(half), true);
  // Eyes (group 3): lid edges at lambda = 0, pupils at the eyeballs' front poles.
  fv["3.1"] = lids_[0].edge_middle;
  fv["3.3"] = lids_[1].edge_middle;
  fv["3.2"] = lids_[2].edge_middle;
  fv["3.4"] = lids_[3].edge_middle;
  fv["3.5"] = eyes_[0].vertices[0];
  fv["3.6"] = eyes_[1].vertices[0];
  // Brows (group 4).
  fv["4.1"] = brow_points_["Linner"];
  fv["4.2"] = brow_points_["Rinner"];
  fv["4.3"] = brow_points_["Lmiddle"];
  fv["4.4"] = brow_points_["Rmiddle"];
  fv["4.5"] = brow_points_["Louter"];
  fv["4.6"] = brow_points_["Router"];
  // Cheeks (group 5).
  fv["5.1"] = nearest(Part::kHead, Side::kBoth, 0.40f, -0.36f, true);
  fv["5.2"] = nearest(Part::kHead, Side::kBoth, -0.40f, -0.36f, true);
  fv["5.3"] = nearest(Part::kHead, Side::kBoth, 0.31f, -0.12f, true);
  fv["5.4"] = nearest(Part::kHead, Side::kBoth, -0.31f, -0.12f, true);
  // Tongue (group 6).
  fv["6.1"] = tongue_points_["tip"];
  fv["6.2"] = tongue_points_["top"];
  // Nose (group 9): nostril borders, tip, and the bottom middle edge 9.15.
  fv["9.1"] = nearest(Part::kHead, Side::kBoth, 0.085f, -0.235f, true);
  fv["9.2"] = nearest(Part::kHead, Side::kBoth, -0.085f, -0.235f, true);
  std::uint32_t tip = head_grid_[0][front_column_];
  for (const auto& r : head_grid_) {
    if (neutral_.positions[r[front_column_]].z() > neutral_.positions[tip].z())
      tip = r[front_column_];
  }
  fv["9.3"] = tip;
  fv["9.15"] = nearest(Part::kHead, Side::kBoth, 0.0f, -0.275f, true);
  // Ears (group 10).
  fv["10.1"] = ear_points_["Ltop"];
  fv["10.2"] = ear_points_["Rtop"];
  fv["10.3"] = ear_points_["Lback"];
  fv["10.4"] = ear_points_["Rback"];
  for (const auto& [name, v] : fv) feature_points_[name] = neutral_.positions[v];
  feature_points_["7.1"] = kSpineTop;
}

void DefaultFace::add_falloff(int fap, const std::string& point, const Eigen::Vector3f& radii,
                              const Eigen::Vector3f& axis, std::initializer_list<Part> parts,
                              Side side) {
  const Eigen::Vector3f centre = feature_points_.at(point);
  int axis_class = 0;
  axis.cwiseAbs().maxCoeff(&axis_class);
  // How far the region grows at the end of the FAP's coding range (BlendedUnits).
  const float radius = radii[axis_class];
  const float farthest =
      static_cast<float>(fap_info(fap).intra_range) * fapu_.of(fap_info(fap).unit);
  // (The vertical FAPs of the jaw and the lips only, whose skin the lip contact keeps from
  // folding: sideways a wider region would drag the nose and the cheeks' creases with a
  // mouth corner, and a cheek's would push the skin into the eye.)
  const bool grows = axis_class == 1 && (fap <= 18 || (fap >= 51 && fap <= 60));
  const float largest =
      grows ? std::clamp(farthest / (BlendedUnits::kSlope * radius), 1.0f, 6.0f) : 1.0f;
  blended_.region(fap, radius, largest);
  for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
    if (std::find(parts.begin(), parts.end(), b_.part[v]) == parts.end()) continue;
    if (side != Side::kBoth && b_.side[v] != Side::kBoth && b_.side[v] != side) continue;
    const Eigen::Vector3f& p = neutral_.positions[v];
    const Eigen::Vector3f d = (p - centre).cwiseQuotient(radii);
    const float distance = d.norm();
    if (distance >= largest) continue;  // the region at its largest
    // Sideways motion of the front skin follows the face's curve (a corner pulled in moves
    // forward with the skin), so what lies behind the skin stays behind it.
    Eigen::Vector3f direction = axis;
    if (axis_class == 0 && b_.part[v] == Part::kHead && p.z() > 0.0f) {
      constexpr float kStep = 0.01f;
      const float slope =
          (skin_z(p.x() + kStep, p.y()) - skin_z(p.x() - kStep, p.y())) / (2.0f * kStep);
      direction.z() = axis.x() * std::clamp(slope, -1.5f, 1.5f);
    }
    blended_.add(fap, v, distance, (p - centre).squaredNorm(), direction, axis_class);
  }
}

void DefaultFace::build_units() {
  const Eigen::Vector3f up = Eigen::Vector3f::UnitY(), down = -up;
  const Eigen::Vector3f left = Eigen::Vector3f::UnitX(), right = -left;
  const Eigen::Vector3f forward = Eigen::Vector3f::UnitZ();
  const auto skin = {Part::kHead};
  // Jaw (3, 14, 15): the lower face, and rigidly the lower teeth, the tongue and the floor
  // of the cavity, by the weight the lower lip gets.
  const Eigen::Vector3f jaw(0.55f, 1.1f, 0.6f);
  const auto jaw_weight = [&](const Eigen::Vector3f& p) {
    const float d = (p - feature_points_.at("2.1")).cwiseQuotient(jaw).norm();
    return d >= 1.0f ? 0.0f : 0.5f * (std::cos(kPi * d) + 1.0f);
  };
  lower_jaw_weight_ = jaw_weight(feature_points_.at("2.3"));
  for (const auto& [fap, axis] : {std::pair{3, down}, {14, forward}, {15, right}}) {
    add_falloff(fap, "2.1", jaw, axis, skin, Side::kLower);
    for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
      const Part p = b_.part[v];
      if (p == Part::kLowerTeeth || p == Part::kTongue) {
        units_.add(fap, v, lower_jaw_weight_ * axis);
      } else if (p == Part::kCavity) {
        const float w = smoothstep(kMouthY + 0.02f, kMouthY - 0.08f, neutral_.positions[v].y());
        if (w > 0.0f) units_.add(fap, v, lower_jaw_weight_ * w * axis);
      }
    }
  }
  // Inner lips (group 2).
  const Eigen::Vector3f mid(0.20f, 0.13f, 0.15f), lateral(0.13f, 0.10f, 0.12f),
      corner(0.16f, 0.13f, 0.14f);
  add_falloff(4, "2.2", mid, down, skin, Side::kUpper);
  add_falloff(5, "2.3", mid, up, skin, Side::kLower);
  add_falloff(6, "2.4", corner, left, skin, Side::kBoth);
  add_falloff(7, "2.5", corner, right, skin, Side::kBoth);
  add_falloff(8, "2.6", lateral, down, skin, Side::kUpper);
  add_falloff(9, "2.7", lateral, down, skin, Side::kUpper);
  add_falloff(10, "2.8", lateral, up, skin, Side::kLower);
  add_falloff(11, "2.9", lateral, up, skin, Side::kLower);
  add_falloff(12, "2.4", corner, up, skin, Side::kBoth);
  add_falloff(13, "2.5", corner, up, skin, Side::kBoth);
  add_falloff(16, "2.3", Eigen::Vector3f(0.2f, 0.1f, 0.15f), forward, skin, Side::kLower);
  add_falloff(17, "2.2", Eigen::Vector3f(0.2f, 0.1f, 0.15f), forward, skin, Side::kUpper);
  add_falloff(18, "2.10", Eigen::Vector3f(0.2f, 0.12f, 0.15f), up, skin, Side::kLower);
  // Eyeball thrust (27, 28): the whole eyeball.
  for (size_t e = 0; e < 2; ++e) {
    for (const std::uint32_t v : eyes_[e].all) units_.add(e == 0 ? 27 : 28, v, forward);
  }
  // Brows (group 4): skin and brow strips together.
  const auto brows = {Part::kHead, Part::kBrow};
  // Raising (31-36): hats along the brow times a raised cosine across it, reaching further
  // up the forehead than down towards the eye.
  for (int k = 0; k < 3; ++k) {
    for (const float side : {1.0f, -1.0f}) {
      const int fap = 31 + 2 * k + (side > 0 ? 0 : 1);
      for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
        if (b_.part[v] != Part::kHead && b_.part[v] != Part::kBrow) continue;
        const Eigen::Vector3f& p = neutral_.positions[v];
        const float a = side * p.x();
        if (a <= -kBrowInner || p.z() < 0.0f) continue;
        const float t = (a - kBrowInner) / (kBrowOuter - kBrowInner);
        const float dy = p.y() - brow_curve_y(t);
        // Flat over the brow's own height, so the strip moves as one piece.
        const float off = std::max(0.0f, std::abs(dy) - 0.03f);
        const float across = raised_cosine(off / (dy > 0.0f ? 0.2f : 0.12f));
        const float w = brow_hat(k, a) * across;
        if (w > 1e-4f) units_.add(fap, v, w * up);
      }
    }
  }
  add_falloff(37, "4.1", Eigen::Vector3f(0.2f, 0.12f, 0.15f), right, brows, Side::kBoth);
  add_falloff(38, "4.2", Eigen::Vector3f(0.2f, 0.12f, 0.15f), left, brows, Side::kBoth);
  // Cheeks (group 5).
  add_falloff(39, "5.1", Eigen::Vector3f(0.2f, 0.2f, 0.25f), left, skin, Side::kBoth);
  add_falloff(40, "5.2", Eigen::Vector3f(0.2f, 0.2f, 0.25f), right, skin, Side::kBoth);
  add_falloff(41, "5.3", Eigen::Vector3f(0.22f, 0.25f, 0.22f), up, skin, Side::kBoth);
  add_falloff(42, "5.4", Eigen::Vector3f(0.22f, 0.25f, 0.22f), up, skin, Side::kBoth);
  // Tongue (group 6). 47 rolls the sides up: a small-angle rotation about the midline,
  // so a vertex rises by |x| per radian.
  const auto tongue = {Part::kTongue};
  const Eigen::Vector3f tip(0.25f, 0.25f, 0.26f);
  add_falloff(43, "6.1", tip, right, tongue, Side::kBoth);
  add_falloff(44, "6.1", tip, up, tongue, Side::kBoth);
  add_falloff(45, "6.1", tip, forward, tongue, Side::kBoth);
  add_falloff(46, "6.2", Eigen::Vector3f(0.3f, 0.3f, 0.3f), up, tongue, Side::kBoth);
  for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
    if (b_.part[v] == Part::kTongue && std::abs(neutral_.positions[v].x()) > 1e-6f) {
      units_.add(47, v, Eigen::Vector3f(0.0f, std::abs(neutral_.positions[v].x()), 0.0f));
    }
  }
  // Outer lips (group 8).
  add_falloff(51, "8.1", mid, down, skin, Side::kUpper);
  add_falloff(52, "8.2", mid, up, skin, Side::kLower);
  add_falloff(53, "8.3", corner, left, skin, Side::kBoth);
  add_falloff(54, "8.4", corner, right, skin, Side::kBoth);
  add_falloff(55, "8.5", lateral, down, skin, Side::kUpper);
  add_falloff(56, "8.6", lateral, down, skin, Side::kUpper);
  add_falloff(57, "8.7", lateral, up, skin, Side::kLower);
  add_falloff(58, "8.8", lateral, up, skin, Side::kLower);
  add_falloff(59, "8.3", corner, up, skin, Side::kBoth);
  add_falloff(60, "8.4", corner, up, skin, Side::kBoth);
  // Nose (group 9).
  const Eigen::Vector3f wing(0.07f, 0.07f, 0.08f), nose(0.12f, 0.10f, 0.15f);
  add_falloff(61, "9.1", wing, left, skin, Side::kBoth);
  add_falloff(62, "9.2", wing, right, skin, Side::kBoth);
  add_falloff(63, "9.3", nose, up, skin, Side::kBoth);
  add_falloff(64, "9.3", nose, right, skin, Side::kBoth);
  // Ears (group 10): each ear moves as one piece, and the skin it grows from goes with it
  // (fully over the ear's root, fading out beyond), so the ear stays on the head.
  const Eigen::Vector3f ear_root(0.765f, 0.06f, -0.10f), ear_reach(0.16f, 0.45f, 0.35f);
  for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
    const Eigen::Vector3f& p = neutral_.positions[v];
    const bool is_left = p.x() > 0.0f;
    float w = 0.0f;
    if (b_.part[v] == Part::kEar) {
      w = 1.0f;
    } else if (b_.part[v] == Part::kHead) {
      const Eigen::Vector3f root(is_left ? ear_root.x() : -ear_root.x(), ear_root.y(),
                                 ear_root.z());
      const float d = (p - root).cwiseQuotient(ear_reach).norm();
      w = raised_cosine(std::max(0.0f, d - 0.5f) / 0.5f);
    }
    if (w <= 1e-4f) continue;
    units_.add(is_left ? 65 : 66, v, w * up);
    units_.add(is_left ? 67 : 68, v, w * (is_left ? left : right));
  }
  // Neck: fixed at the bottom, turning fully with the head at the top.
  for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
    if (b_.part[v] != Part::kNeck) continue;
    neck_.push_back(v);
    neck_weight_.push_back(smoothstep(-1.4f, -0.55f, neutral_.positions[v].y()));
  }
}

void DefaultFace::build_lip_columns() {
  constexpr float kAbove = 0.22f, kBelow = 0.32f;  // how far from the mouth line rows count
  for (size_t j = right_corner_ + 1; j < left_corner_; ++j) {
    LipColumn column;
    column.upper = head_grid_[mouth_row_][j];
    column.lower = lower_slit_[j];
    for (size_t i = 0; i < head_grid_.size(); ++i) {
      if (i == mouth_row_) continue;
      const std::uint32_t v = head_grid_[i][j];
      const float h = neutral_.positions[v].y() - kMouthY;
      if (i < mouth_row_ && h > 0.0f && h < kAbove) column.above.push_back({v, h});
      if (i > mouth_row_ && h < 0.0f && -h < kBelow) column.below.push_back({v, -h});
    }
    lip_columns_.push_back(std::move(column));
  }
  std::sort(lip_columns_.begin(), lip_columns_.end(), [&](const LipColumn& a, const LipColumn& b) {
    return neutral_.positions[a.upper].x() < neutral_.positions[b.upper].x();
  });
  for (const LipColumn& column : lip_columns_) {
    lip_column_x_.push_back(neutral_.positions[column.upper].x());
  }
  for (std::uint32_t v = 0; v < neutral_.positions.size(); ++v) {
    if (b_.part[v] == Part::kTongue) tongue_.push_back(v);
    if (b_.part[v] != Part::kCavity) continue;
    const float y = neutral_.positions[v].y();
    cavity_.push_back({v, y < kMouthY ? smoothstep(kMouthY, kMouthY - 0.2f, y)
                                      : -smoothstep(kMouthY, kMouthY + 0.2f, y)});
  }
}

// A smooth min(a, b) over a width k: a itself when a <= b - k, b when a >= b + k.
float soft_min(float a, float b, float k) {
  if (a <= b - k) return a;
  if (a >= b + k) return b;
  const float t = (a - (b - k)) / (2.0f * k);  // 0..1
  return a - k * t * t;
}

void DefaultFace::resolve_lips(std::vector<Eigen::Vector3f>& positions) const {
  // Lips that meet press on each other at the middle of their overlap instead of crossing;
  // the skin rows beyond each inner lip keep at least kKeep of their neutral distance from
  // it, so nothing folds over the lip line.
  constexpr float kKeep = 0.1f;
  for (const LipColumn& column : lip_columns_) {
    float& u = positions[column.upper].y();
    float& l = positions[column.lower].y();
    if (l > u) u = l = 0.5f * (u + l);
    for (const auto& [v, h] : column.below) {
      float& y = positions[v].y();
      y = soft_min(y, l - kKeep * h, 0.15f * (1.0f - kKeep) * h);
    }
    for (const auto& [v, h] : column.above) {
      float& y = positions[v].y();
      y = -soft_min(-y, -(u + kKeep * h), 0.15f * (1.0f - kKeep) * h);
    }
  }
  // The lower teeth go sideways with the jaw (15) only as far as the mouth holds them:
  // their shift eases off towards kTeethSideways, so a jaw shifted far does not push them
  // out through the cheek.
  constexpr float kTeethSideways = 0.06f;
  {
    const Teeth& t = teeth_[1];
    const float shift = positions[t.sample].x() - neutral_.positions[t.sample].x();
    const float held = kTeethSideways * std::tanh(shift / kTeethSideways);
    if (shift != held) {
      for (const std::uint32_t v : t.vertices) positions[v].x() -= shift - held;
    }
  }
  // The lips rest on the teeth: pushed back (16, 17 negative) they stop in front of the
  // arcs instead of passing behind them.
  constexpr float kOnTeeth = 0.008f;
  for (const LipColumn& column : lip_columns_) {
    for (int k = 0; k < 2; ++k) {
      const Teeth& t = teeth_[static_cast<size_t>(k)];
      const Eigen::Vector3f shift = positions[t.sample] - neutral_.positions[t.sample];
      const auto rest_on = [&](std::uint32_t v) {
        Eigen::Vector3f& p = positions[v];
        const float x = p.x() - shift.x();
        if (std::abs(x) >= t.radius) return;
        const float front = t.axis_z + shift.z() + std::sqrt(t.radius * t.radius - x * x);
        // Never further forward than the skin's own neutral place (neutral stays neutral).
        p.z() = std::max(p.z(), std::min(front + kOnTeeth, neutral_.positions[v].z()));
      };
      rest_on(k == 0 ? column.upper : column.lower);
      for (const auto& [v, h] : k == 0 ? column.above : column.below) {
        if (h < 0.06f) rest_on(v);
      }
    }
  }
  // The tongue stays between the cheeks: sideways it is pressed flat against them (within
  // the teeth's half width) instead of passing through.
  constexpr float kTongueSide = 0.2f;
  for (const std::uint32_t v : tongue_) {
    float& x = positions[v].x();
    x = std::clamp(x, -kTongueSide, kTongueSide);
  }
  // The tongue stays behind the lips where they are closed: no tongue vertex comes further
  // forward than kTongueBehind behind the lips (and the skin just below them), except
  // through the opening between them, and there at most kThroughOpening times the
  // opening's half height (less kOpening and half of kTongueThinnest: `inner`). Across x the limit
  // and the half height are the lower envelopes of the columns' values with slopes kLimitSlope and
  // kMarginSlope (never more than a column allows, so nothing passes closed lips; the lips' depth
  // and opening change steeply towards the corners, and a tongue sliding sideways along them would
  // otherwise be pushed as steeply). Everything is continuous in the positions, so the
  // tongue moves continuously with every FAP (spec/face.md, "Continuity"): as the lips
  // part, it comes out through them gradually instead of all at once.
  constexpr float kTongueBehind = 0.012f, kOpening = 0.004f, kTongueThinnest = 0.01f;
  constexpr float kThroughOpening = 4.0f, kLimitSlope = 1.0f, kMarginSlope = 0.5f;
  if (!lip_columns_.empty()) {
    thread_local std::vector<Eigen::Vector3f> lips;  // per column: upper y, lower y, limit z
    lips.resize(lip_columns_.size());
    for (size_t c = 0; c < lip_columns_.size(); ++c) {
      const LipColumn& column = lip_columns_[c];
      float limit = std::min(positions[column.upper].z(), positions[column.lower].z());
      for (const auto& [row, h] : column.below) {
        if (h < 0.1f) limit = std::min(limit, positions[row].z());
      }
      lips[c] = {positions[column.upper].y(), positions[column.lower].y(), limit - kTongueBehind};
    }
    for (const std::uint32_t v : tongue_) {
      Eigen::Vector3f& p = positions[v];
      float limit = std::numeric_limits<float>::max();
      float half = std::numeric_limits<float>::max();  // the opening's half height
      for (size_t c = 0; c < lips.size(); ++c) {
        const float dx = std::abs(p.x() - lip_column_x_[c]);
        limit = std::min(limit, lips[c].z() + kLimitSlope * dx);
        half = std::min(half, 0.5f * (lips[c].x() - lips[c].y()) + kMarginSlope * dx);
      }
      // Inside the opening, less kOpening and half of kTongueThinnest from each lip.
      const float inner = std::max(0.0f, half - kOpening - 0.5f * kTongueThinnest);
      p.z() = std::min(p.z(), limit + kThroughOpening * inner);
    }
  }
  // The cavity opens at least as far as the lips: its floor goes down with the lowest
  // point of the lower lip, its roof up with the highest of the upper lip.
  float down = 0.0f, up = 0.0f;
  for (const LipColumn& column : lip_columns_) {
    down = std::min(down, positions[column.lower].y() - neutral_.positions[column.lower].y());
    up = std::max(up, positions[column.upper].y() - neutral_.positions[column.upper].y());
  }
  // Sideways as far as the lips reach beyond their neutral ends (the jaw shifted far
  // slides the lower lip past the bag's side): the bag stretches on that side, never beyond
  // the cheeks (kBagReach, inside the head's half width at the mouth).
  float beyond_left = 0.0f, beyond_right = 0.0f;
  for (const LipColumn& column : lip_columns_) {
    for (const std::uint32_t v : {column.upper, column.lower}) {
      const float dx = positions[v].x() - neutral_.positions[v].x();
      if (neutral_.positions[v].x() > 0.0f) beyond_left = std::max(beyond_left, dx);
      if (neutral_.positions[v].x() < 0.0f) beyond_right = std::max(beyond_right, -dx);
    }
  }
  // Each side of the bag goes out at least as far, fading to nothing at the middle (so no
  // part of it moves further than the lips did).
  constexpr float kBagHalfWidth = 0.22f, kBagReach = 0.33f;
  const float out_left = std::min(beyond_left, kBagReach - kBagHalfWidth);
  const float out_right = std::min(beyond_right, kBagReach - kBagHalfWidth);
  // (Applied at every frame, also when neither side reaches out: a clamp that only starts
  // once a lip moves out would make the bag jump.)
  for (const auto& [v, share] : cavity_) {
    float& x = positions[v].x();
    const float rest = neutral_.positions[v].x();
    const float t = std::min(1.0f, std::abs(rest) / kBagHalfWidth);
    x = rest > 0.0f ? std::max(x, rest + t * out_left) : std::min(x, rest - t * out_right);
  }
  // ... but not below the chin (also at every frame, for the same reason).
  const float chin = positions[feature_vertices_.at("2.1")].y() + 0.05f;
  for (const auto& [v, share] : cavity_) {
    const float rest = neutral_.positions[v].y();
    float& y = positions[v].y();
    y = share > 0.0f ? std::min(y, std::max(rest + share * down, chin))
                     : std::max(y, rest - share * up);
  }
}

void DefaultFace::deform_eye(const Eye& eye, const FapFrame& frame,
                             std::vector<Eigen::Vector3f>& out) const {
  const auto value = [&](int fap) { return frame.has(fap) ? frame.get(fap) : 0.0; };
  const double yaw = value(eye.yaw_fap), pitch = value(eye.pitch_fap);
  const double dilate = value(eye.dilate_fap);
  if (yaw == 0.0 && pitch == 0.0 && dilate == 0.0) return;
  if (dilate != 0.0) {
    // Dilation: the pupil's radius grows by value x IRISD, within a sensible range; the
    // rings of the iris follow it.
    const float radius = std::clamp(kPupilRadius + static_cast<float>(dilate) * fapu_.irisd,
                                    0.3f * kPupilRadius, 0.85f * kIrisRadius);
    const std::vector<float> rings = eye_ring_angles(radius);
    for (size_t i = 0; i < eye.vertices.size(); ++i) {
      if (eye.ring[i] < 0) continue;
      const float beta = rings[static_cast<size_t>(eye.ring[i])];
      out[eye.vertices[i]] =
          eye.centre + kEyeRadius * Eigen::Vector3f(std::sin(beta) * eye.cos_azimuth[i],
                                                    std::sin(beta) * eye.sin_azimuth[i],
                                                    std::cos(beta));
    }
  }
  if (yaw != 0.0 || pitch != 0.0) {
    // Positive yaw turns the gaze to +x (a rotation about +y), positive pitch down (+x).
    const float au = fapu_.of(Fapu::kAu);
    const Eigen::Matrix3f rotation =
        (Eigen::AngleAxisf(static_cast<float>(yaw) * au, Eigen::Vector3f::UnitY()) *
         Eigen::AngleAxisf(static_cast<float>(pitch) * au, Eigen::Vector3f::UnitX()))
            .toRotationMatrix();
    for (const std::uint32_t v : eye.all) out[v] = eye.centre + rotation * (out[v] - eye.centre);
  }
}

void DefaultFace::deform_lid(const Lid& lid, const FapFrame& frame,
                             std::vector<Eigen::Vector3f>& out) const {
  if (!frame.has(lid.fap) || frame.get(lid.fap) == 0.0) return;
  // The edge's feature point moves by value x IRISD in y, exactly: solve for its new
  // elevation on the shell; the rows between the edge and the far row spread evenly.
  const float shift = lid.sign * static_cast<float>(frame.get(lid.fap)) * fapu_.irisd;
  const float edge = radians(lid.edge_degrees);
  // Beyond kLidSteep the edge's height eases towards the shell's pole instead of reaching
  // it: the edge runs over the top of the shell there, where a little more height is a
  // long way round, so an exact height would move it ever faster (spec/face.md,
  // "Continuity"). The ease keeps the slope where it reaches kLidSteep and tends to 0.995.
  constexpr float kLidSteep = 0.9f, kLidTop = 0.995f;
  float sin_edge = std::sin(edge) - shift / lid.radius;
  if (std::abs(sin_edge) > kLidSteep) {
    const float room = kLidTop - kLidSteep;
    sin_edge = std::copysign(kLidSteep + room * std::tanh((std::abs(sin_edge) - kLidSteep) / room),
                             sin_edge);
  }
  float new_edge = std::asin(sin_edge);
  const float far = radians(lid.far_degrees);
  // Keep the edge short of the far row, so the shell never folds over itself.
  new_edge = lid.sign > 0 ? std::min(new_edge, far - radians(2.0f))
                          : std::max(new_edge, far + radians(2.0f));
  for (size_t i = 0; i < lid.vertices.size(); ++i) {
    const float alpha = new_edge + lid.row_fraction[i] * (far - new_edge);
    out[lid.vertices[i]] =
        lid.centre + lid.radius * Eigen::Vector3f(std::cos(alpha) * lid.sin_lambda[i],
                                                  std::sin(alpha),
                                                  std::cos(alpha) * lid.cos_lambda[i]);
  }
}

void DefaultFace::deform(const FapFrame& input, Mesh& out) const {
  const FapFrame frame = effective_frame(input);
  if (out.positions.size() != neutral_.positions.size() ||
      out.triangles.size() != neutral_.triangles.size()) {
    out = neutral_;
  } else {
    std::copy(neutral_.positions.begin(), neutral_.positions.end(), out.positions.begin());
  }
  for (const Eye& eye : eyes_) deform_eye(eye, frame, out.positions);
  units_.apply(frame, fapu_, out.positions);
  blended_.apply(frame, fapu_, out.positions);
  resolve_lips(out.positions);
  for (const Lid& lid : lids_) deform_lid(lid, frame, out.positions);
  // Head rotation about the top of the spine (7.1): pitch (48, positive down: about +x),
  // yaw (49, positive left: about +y), roll (50, positive right: about +z).
  const auto value = [&](int fap) {
    return frame.has(fap) ? static_cast<float>(frame.get(fap)) * fapu_.of(Fapu::kAu) : 0.0f;
  };
  const float pitch = value(48), yaw = value(49), roll = value(50);
  if (pitch != 0.0f || yaw != 0.0f || roll != 0.0f) {
    const auto rotation = [&](float weight) {
      return (Eigen::AngleAxisf(weight * yaw, Eigen::Vector3f::UnitY()) *
              Eigen::AngleAxisf(weight * pitch, Eigen::Vector3f::UnitX()) *
              Eigen::AngleAxisf(weight * roll, Eigen::Vector3f::UnitZ()))
          .toRotationMatrix();
    };
    const Eigen::Matrix3f full = rotation(1.0f);
    for (const std::uint32_t v : rigid_head_) {
      out.positions[v] = kSpineTop + full * (out.positions[v] - kSpineTop);
    }
    for (size_t i = 0; i < neck_.size(); ++i) {
      const std::uint32_t v = neck_[i];
      out.positions[v] = kSpineTop + rotation(neck_weight_[i]) * (out.positions[v] - kSpineTop);
    }
  }
  recompute_normals(out);
}

}  // namespace

std::unique_ptr<Face> make_default_face() { return std::make_unique<DefaultFace>(); }

}  // namespace fapx

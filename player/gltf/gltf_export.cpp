#include "player/gltf/gltf_export.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string_view>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/error_kinds.h"
#include "core/fap_table.h"
#include "patterns/codebook.h"
#include "player/playback/frame_source.h"

namespace fapx {

namespace {

using nlohmann::json;

constexpr int kFirstHeadFap = 48;  // 48 pitch, 49 yaw, 50 roll: the node's rotation
constexpr int kLastHeadFap = 50;
bool is_head_fap(int fap) { return fap >= kFirstHeadFap && fap <= kLastHeadFap; }

// The largest coordinate of the neutral mesh: tolerances are relative to it.
double mesh_extent(const Mesh& mesh) {
  double extent = 1e-6;
  for (const Eigen::Vector3f& p : mesh.positions)
    extent = std::max(extent, static_cast<double>(p.cwiseAbs().maxCoeff()));
  return extent;
}

// Linear within this many model units per unit of extent: a few float roundings of the
// deformation's sums (linear FAPs depart by at most 1.3e-7 model units, the others by at
// least 3e-5, on faces of extent about 1; spec/gltf.md).
constexpr double kLinearTolerance = 2e-6;
// A baked residual below this (per unit of extent) is float rounding, not deformation.
constexpr double kResidualKeep = 1e-6;
// A normal's residual below this is invisible (normals are unit vectors).
constexpr double kNormalKeep = 1e-4;
// A frame of FAP targets alone whose summed normals turn one by more than this (about 3
// degrees) is baked for its normals.
constexpr double kNormalBake = 0.05;

// The normals as glTF wants them: unit length (a vertex without one gets +z).
std::vector<Eigen::Vector3f> unit_normals(const Mesh& mesh) {
  std::vector<Eigen::Vector3f> normals = mesh.normals;
  normals.resize(mesh.positions.size(), Eigen::Vector3f::UnitZ());
  for (Eigen::Vector3f& n : normals) {
    const float length = n.norm();
    n = length > 1e-6f ? Eigen::Vector3f(n / length) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

FapFrame single(int fap, double value) {
  FapFrame frame;
  frame.set(fap, value);
  return frame;
}

// The largest |a - b - scale x t| over the vertices.
double departure(const Mesh& a, const Mesh& b, double scale,
                 const std::vector<Eigen::Vector3f>& t) {
  double worst = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d d =
        a.positions[i].cast<double>() - b.positions[i].cast<double>() - scale * t[i].cast<double>();
    worst = std::max(worst, d.cwiseAbs().maxCoeff());
  }
  return worst;
}

struct Sparse {
  std::vector<std::uint32_t> indices;
  std::vector<Eigen::Vector3f> values;
  bool operator==(const Sparse&) const = default;
};

// A baked target: what the FAP targets leave of a frame's positions and normals.
struct Baked {
  Sparse positions;
  Sparse normals;
  bool operator==(const Baked&) const = default;
};

// The buffer being built and the bufferViews and accessors that point into it.
class Builder {
 public:
  json views = json::array();
  json accessors = json::array();
  std::vector<std::uint8_t> bin;

  int view(const void* data, std::size_t size, int target) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (target != 0) v["target"] = target;
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), bytes, bytes + size);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }
  int add(json accessor) {
    accessors.push_back(std::move(accessor));
    return static_cast<int>(accessors.size()) - 1;
  }
  // Float components, count elements of n components each; min and max as written.
  int floats(const float* data, std::size_t count, int n, const char* type, int target,
             bool bounds) {
    json a = {{"bufferView", view(data, count * static_cast<std::size_t>(n) * 4, target)},
              {"componentType", 5126},
              {"count", count},
              {"type", type}};
    if (bounds) {
      a["min"] = component_min(data, count, n, false);
      a["max"] = component_min(data, count, n, true);
    }
    return add(a);
  }
  int vec3(const std::vector<Eigen::Vector3f>& v, int target, bool bounds) {
    return floats(v.empty() ? nullptr : v[0].data(), v.size(), 3, "VEC3", target, bounds);
  }
  // A VEC3 accessor of count elements, zero but at sparse.indices.
  // min and max only where glTF asks for them (POSITION).
  int sparse_vec3(const Sparse& sparse, std::size_t count, bool bounds) {
    std::vector<float> values;
    values.reserve(sparse.values.size() * 3);
    for (const Eigen::Vector3f& v : sparse.values)
      values.insert(values.end(), {v.x(), v.y(), v.z()});
    json lo = component_min(values.data(), sparse.values.size(), 3, false);
    json hi = component_min(values.data(), sparse.values.size(), 3, true);
    if (sparse.values.size() < count) {  // the elements left at zero count too
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c].get<double>(), 0.0);
        hi[c] = std::max(hi[c].get<double>(), 0.0);
      }
    }
    json a = {{"componentType", 5126}, {"count", count}, {"type", "VEC3"}};
    if (bounds) {
      a["min"] = lo;
      a["max"] = hi;
    }
    if (sparse.indices.empty()) return add(a);  // all zero
    const int indices = view(sparse.indices.data(), sparse.indices.size() * 4, 0);
    const int data = view(values.data(), values.size() * 4, 0);
    a["sparse"] = {{"count", sparse.indices.size()},
                   {"indices", {{"bufferView", indices}, {"componentType", 5125}}},
                   {"values", {{"bufferView", data}}}};
    return add(a);
  }

 private:
  // Per component, the smallest (or largest) value as a double equal to the float written.
  static json component_min(const float* data, std::size_t count, int n, bool largest) {
    json out = json::array();
    for (int c = 0; c < n; ++c) {
      float best = count > 0 ? data[c] : 0.0f;
      for (std::size_t i = 1; i < count; ++i) {
        const float v = data[i * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)];
        best = largest ? std::max(best, v) : std::min(best, v);
      }
      out.push_back(static_cast<double>(best));
    }
    return out;
  }
};

// A target as sparse (its nonzero vertices) when that is smaller, else dense.
int add_target(Builder& builder, const std::vector<Eigen::Vector3f>& t, bool bounds) {
  Sparse sparse;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == Eigen::Vector3f::Zero()) continue;
    sparse.indices.push_back(static_cast<std::uint32_t>(i));
    sparse.values.push_back(t[i]);
  }
  if (sparse.indices.size() * 2 < t.size()) return builder.sparse_vec3(sparse, t.size(), bounds);
  return builder.vec3(t, 34962, bounds);
}

std::string fap_target_name(int fap) {
  return "fap_" + std::to_string(fap) + "_" + std::string(fap_info(fap).name);
}

std::string frame_name(std::size_t index) {
  std::string digits = std::to_string(index);
  if (digits.size() < 5) digits.insert(0, 5 - digits.size(), '0');
  return "frame_" + digits;
}

bool ends_with(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

LinearModel measure_linearity(const Face& face) {
  const Mesh& neutral = face.neutral();
  const std::size_t count = neutral.positions.size();
  const std::vector<Eigen::Vector3f> neutral_normals = unit_normals(neutral);
  LinearModel model;
  model.tolerance = kLinearTolerance * mesh_extent(neutral);
  // Backgrounds: every other FAP at 0 (present, which matters where FAPs are blended), and
  // three random frames with about half the FAPs at up to half their inter range.
  std::vector<FapFrame> backgrounds(4);
  std::mt19937 random(20261224u);
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
    if (is_head_fap(fap)) continue;
    backgrounds[0].set(fap, 0.0);
    const double half = fap_info(fap).inter_range / 2.0;
    for (std::size_t b = 1; b < backgrounds.size(); ++b) {
      if (random() % 2 == 0) continue;
      const double u = std::uniform_real_distribution<double>(-1.0, 1.0)(random);
      backgrounds[b].set(fap, std::round((fap_info(fap).unidirectional ? std::abs(u) : u) * half));
    }
  }
  Mesh moved, base, probe_mesh;
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
    if (is_head_fap(fap)) continue;
    const FapInfo& info = fap_info(fap);
    FapLinearity row;
    row.fap = fap;
    row.probe = static_cast<float>(info.inter_range > 0 ? info.inter_range : 100);
    face.deform(single(fap, row.probe), probe_mesh);
    std::vector<Eigen::Vector3f> target(count), normal_target(count);
    const std::vector<Eigen::Vector3f> probe_normals = unit_normals(probe_mesh);
    for (std::size_t i = 0; i < count; ++i) {
      normal_target[i] = probe_normals[i] - neutral_normals[i];
      target[i] = probe_mesh.positions[i] - neutral.positions[i];
      if (target[i].cwiseAbs().maxCoeff() > model.tolerance) ++row.vertices;
    }
    // Homogeneous: value / probe x target alone, over the values a track uses (negative
    // values of a unidirectional FAP are clamped to 0 before they are weights).
    // The ends of the FAP's coding range too: a turn departs from a line by the square of
    // its angle, so the largest values show it best.
    const double end = std::max(row.probe * 1.5, static_cast<double>(info.intra_range));
    std::vector<double> values = {row.probe / 3.0, row.probe / 2.0, end};
    if (!info.unidirectional) values.insert(values.end(), {-row.probe / 2.0, -end});
    for (const double value : values) {
      face.deform(single(fap, value), moved);
      row.error = std::max(row.error, departure(moved, neutral, value / row.probe, target));
    }
    // Additive: the same over each background, against the background without the FAP
    // (not needed where the FAP alone departs tenfold, or moves nothing).
    for (FapFrame background : backgrounds) {
      if (row.error > 10 * model.tolerance || row.vertices == 0) break;
      background.clear(fap);
      face.deform(background, base);
      for (const double value : {values[1], values.back()}) {
        FapFrame frame = background;
        frame.set(fap, value);
        face.deform(frame, moved);
        row.error = std::max(row.error, departure(moved, base, value / row.probe, target));
      }
    }
    row.linear = row.error <= model.tolerance;
    if (row.linear && row.vertices > 0) {
      model.faps.push_back(fap);
      model.probes.push_back(row.probe);
      model.targets.push_back(std::move(target));
      model.normal_targets.push_back(std::move(normal_target));
    }
    model.rows.push_back(row);
  }
  return model;
}

GltfAsset build_gltf(const Face& face, const LinearModel& model,
                     const std::vector<FapFrame>& frames, double fps, const GltfOptions& options) {
  if (frames.empty()) throw Error("glTF export: the track has no frames");
  if (!valid_fps(fps))
    throw Error("glTF export: frame rate " + std::to_string(fps) + " is outside (0, 1e6]");
  const Mesh& neutral = face.neutral();
  const std::size_t count = neutral.positions.size();
  const double extent = mesh_extent(neutral);
  GltfAsset asset;
  GltfStats& stats = asset.stats;
  stats.frames = frames.size();
  stats.vertices = count;

  // The frame times, strictly increasing as floats.
  std::vector<float> times(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    times[k] = static_cast<float>(static_cast<double>(k) / fps);
    if (k > 0 && !(times[k] > times[k - 1])) {
      throw Error("glTF export: frames " + std::to_string(k - 1) + " and " + std::to_string(k) +
                  " get the same time as a float at " + std::to_string(fps) +
                  " fps; export fewer frames (--frames)");
    }
  }

  // The values deform applies, and the linear FAPs the track moves.
  std::vector<FapFrame> effective(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) effective[k] = face.effective_frame(frames[k]);
  std::vector<std::size_t> used;  // indices into model.faps
  for (std::size_t j = 0; j < model.faps.size(); ++j) {
    const int fap = model.faps[j];
    for (const FapFrame& e : effective) {
      if (e.has(fap) && e.get(fap) != 0.0) {
        used.push_back(j);
        break;
      }
    }
  }

  const auto& points = face.feature_points();
  const auto pivot_it = points.find("7.1");
  const Eigen::Vector3f pivot =
      pivot_it != points.end() ? pivot_it->second : Eigen::Vector3f::Zero();
  const double au = face.fapu().of(Fapu::kAu);

  std::vector<float> linear_weights(frames.size() * used.size(), 0.0f);
  std::vector<float> rotations(frames.size() * 4);
  const std::vector<Eigen::Vector3f> neutral_normals = unit_normals(neutral);
  // Vertices of no triangle are not drawn: their normals are left as they are.
  std::vector<bool> drawn(count, false);
  for (const auto& t : neutral.triangles)
    for (const std::uint32_t v : t) drawn[v] = true;
  std::vector<Baked> baked;
  std::vector<std::size_t> baked_first_frame;
  std::vector<long> frame_target(frames.size(), -1);
  std::uint64_t baked_bytes = 0;
  Mesh deformed;
  std::vector<Eigen::Vector3d> local(count);
  std::vector<Eigen::Vector3f> linear(count), linear_normals(count);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    face.deform(frames[k], deformed);
    const FapFrame& e = effective[k];
    const auto angle = [&](int fap) { return e.has(fap) ? e.get(fap) * au : 0.0; };
    const Eigen::Quaterniond exact = Eigen::AngleAxisd(angle(49), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(angle(48), Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(angle(50), Eigen::Vector3d::UnitZ());
    Eigen::Quaternionf q = exact.cast<float>();
    q.normalize();
    if (angle(48) != 0.0 || angle(49) != 0.0 || angle(50) != 0.0) stats.head_rotation = true;
    rotations[4 * k + 0] = q.x();
    rotations[4 * k + 1] = q.y();
    rotations[4 * k + 2] = q.z();
    rotations[4 * k + 3] = q.w();
    // The mesh in the node's frame: the rotation about the pivot undone.
    const Eigen::Matrix3f rf = q.toRotationMatrix();
    const Eigen::Matrix3d r = rf.cast<double>();
    for (std::size_t i = 0; i < count; ++i) {
      local[i] = pivot.cast<double>() +
                 r.transpose() * (deformed.positions[i].cast<double>() - pivot.cast<double>());
    }
    // What the FAP targets give, summed in float as a player does.
    linear = neutral.positions;
    linear_normals = neutral_normals;
    for (std::size_t u = 0; u < used.size(); ++u) {
      const int fap = model.faps[used[u]];
      const float w = e.has(fap) ? static_cast<float>(e.get(fap) / model.probes[used[u]]) : 0.0f;
      linear_weights[k * used.size() + u] = w;
      if (w == 0.0f) continue;
      const std::vector<Eigen::Vector3f>& t = model.targets[used[u]];
      const std::vector<Eigen::Vector3f>& nt = model.normal_targets[used[u]];
      for (std::size_t i = 0; i < count; ++i) {
        linear[i] += w * t[i];
        linear_normals[i] += w * nt[i];
      }
    }
    // The rest is baked.
    Baked residual;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3f d = (local[i] - linear[i].cast<double>()).cast<float>();
      if (d.cwiseAbs().maxCoeff() <= kResidualKeep * extent) continue;
      residual.positions.indices.push_back(static_cast<std::uint32_t>(i));
      residual.positions.values.push_back(d);
    }
    // A baked frame's normals are deform's too. A frame whose positions the FAP targets give
    // gets the sum of their normal differences, unless that turns a normal by more than
    // kNormalBake: then it is baked for its normals alone (spec/gltf.md).
    const std::vector<Eigen::Vector3f> normals = unit_normals(deformed);
    bool bake = !residual.positions.indices.empty();
    for (std::size_t i = 0; i < count && !bake; ++i) {
      if (!drawn[i]) continue;
      const Eigen::Vector3f n = rf.transpose() * normals[i];
      bake = (linear_normals[i].normalized() - n).norm() > kNormalBake;
    }
    if (bake) {
      if (residual.positions.indices.empty()) ++stats.normal_baked_frames;
      for (std::size_t i = 0; i < count; ++i) {
        if (!drawn[i]) continue;
        const Eigen::Vector3f d = rf.transpose() * normals[i] - linear_normals[i];
        if (d.cwiseAbs().maxCoeff() <= kNormalKeep) continue;
        residual.normals.indices.push_back(static_cast<std::uint32_t>(i));
        residual.normals.values.push_back(d);
      }
    }
    if (bake) {
      ++stats.baked_frames;
      const auto same = std::find(baked.begin(), baked.end(), residual);
      if (same != baked.end()) {
        frame_target[k] = same - baked.begin();
      } else {
        frame_target[k] = static_cast<long>(baked.size());
        stats.baked_values += residual.positions.indices.size();
        baked_bytes += 16 * (residual.positions.indices.size() + residual.normals.indices.size());
        baked.push_back(std::move(residual));
        baked_first_frame.push_back(k);
      }
    }
    // The asset's size so far (targets at 16 bytes a stored vertex, weights at 4), held to
    // the limit before it is built: a long track on the default face bakes ~100 KB a frame
    // and its weights grow as frames x targets.
    const std::uint64_t weight_bytes = 4ull * (k + 1) * (used.size() + baked.size());
    if (baked_bytes + weight_bytes > options.max_bytes) {
      throw Error("glTF export: the asset passes " + std::to_string(options.max_bytes >> 20) +
                  " MiB at frame " + std::to_string(k) + " of " + std::to_string(frames.size()) +
                  "; export a part of the track (--frames A:B)");
    }
    // What a player shows at this key, against deform.
    std::vector<Eigen::Vector3f> shown = linear;
    if (frame_target[k] >= 0) {
      const Sparse& s = baked[static_cast<std::size_t>(frame_target[k])].positions;
      for (std::size_t n = 0; n < s.indices.size(); ++n) shown[s.indices[n]] += s.values[n];
    }
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3f world = pivot + rf * (shown[i] - pivot);
      stats.max_reconstruction_error =
          std::max(stats.max_reconstruction_error,
                   static_cast<double>((world - deformed.positions[i]).cwiseAbs().maxCoeff()));
    }
  }
  stats.linear_targets = used.size();
  stats.baked_targets = baked.size();

  Builder b;
  // The neutral mesh.
  std::vector<Eigen::Vector3f> colors = neutral.colors;
  colors.resize(count, Eigen::Vector3f::Ones());
  for (Eigen::Vector3f& c : colors) c = c.cwiseMax(0.0f).cwiseMin(1.0f);
  json attributes = {{"POSITION", b.vec3(neutral.positions, 34962, true)},
                     {"NORMAL", b.vec3(neutral_normals, 34962, false)},
                     {"COLOR_0", b.vec3(colors, 34962, false)}};
  std::vector<std::uint32_t> indices;
  indices.reserve(neutral.triangles.size() * 3);
  for (const auto& t : neutral.triangles) indices.insert(indices.end(), t.begin(), t.end());
  const int index_accessor =
      b.add({{"bufferView", b.view(indices.data(), indices.size() * 4, 34963)},
             {"componentType", 5125},
             {"count", indices.size()},
             {"type", "SCALAR"}});
  // The morph targets: the FAPs', then the baked frames'.
  json targets = json::array();
  json names = json::array();
  for (const std::size_t j : used) {
    targets.push_back({{"POSITION", add_target(b, model.targets[j], true)},
                       {"NORMAL", add_target(b, model.normal_targets[j], false)}});
    names.push_back(fap_target_name(model.faps[j]));
  }
  for (std::size_t n = 0; n < baked.size(); ++n) {
    targets.push_back({{"POSITION", b.sparse_vec3(baked[n].positions, count, true)},
                       {"NORMAL", b.sparse_vec3(baked[n].normals, count, false)}});
    names.push_back(frame_name(baked_first_frame[n]));
  }
  json primitive = {
      {"attributes", attributes}, {"indices", index_accessor}, {"material", 0}, {"mode", 4}};
  json mesh = {{"name", options.name}, {"primitives", json::array({primitive})}};
  const std::size_t target_count = targets.size();
  if (target_count > 0) {
    mesh["primitives"][0]["targets"] = targets;
    mesh["weights"] = std::vector<double>(target_count, 0.0);
    mesh["extras"] = {{"targetNames", names}};
  }
  // The animation: weights per key, the head's rotation per key.
  const int time_accessor = b.floats(times.data(), times.size(), 1, "SCALAR", 0, true);
  json samplers = json::array();
  json channels = json::array();
  if (target_count > 0) {
    std::vector<float> weights(frames.size() * target_count, 0.0f);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      for (std::size_t u = 0; u < used.size(); ++u)
        weights[k * target_count + u] = linear_weights[k * used.size() + u];
      if (frame_target[k] >= 0)
        weights[k * target_count + used.size() + static_cast<std::size_t>(frame_target[k])] = 1.0f;
    }
    samplers.push_back({{"input", time_accessor},
                        {"output", b.floats(weights.data(), weights.size(), 1, "SCALAR", 0, false)},
                        {"interpolation", "LINEAR"}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", 1}, {"path", "weights"}}}});
  }
  samplers.push_back({{"input", time_accessor},
                      {"output", b.floats(rotations.data(), frames.size(), 4, "VEC4", 0, false)},
                      {"interpolation", "LINEAR"}});
  channels.push_back(
      {{"sampler", samplers.size() - 1}, {"target", {{"node", 0}, {"path", "rotation"}}}});

  json head = {{"name", options.name + "_head"}, {"children", {1}}};
  json body = {{"name", options.name}, {"mesh", 0}};
  if (pivot != Eigen::Vector3f::Zero()) {
    head["translation"] = {pivot.x(), pivot.y(), pivot.z()};
    body["translation"] = {-pivot.x(), -pivot.y(), -pivot.z()};
  }
  json buffer = {{"byteLength", b.bin.size()}};
  if (!options.buffer_uri.empty()) buffer["uri"] = options.buffer_uri;
  const json gltf = {{"asset", {{"version", "2.0"}, {"generator", "fapx export"}}},
                     {"scene", 0},
                     {"scenes", {{{"name", options.name}, {"nodes", {0}}}}},
                     {"nodes", {head, body}},
                     {"meshes", {mesh}},
                     {"materials",
                      {{{"name", "skin"},
                        {"pbrMetallicRoughness",
                         {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
                          {"metallicFactor", 0.0},
                          {"roughnessFactor", 0.7}}},
                        {"doubleSided", options.double_sided}}}},
                     {"animations",
                      {{{"name", options.name},
                        {"samplers", samplers},
                        {"channels", channels},
                        {"extras", {{"fps", fps}, {"frames", frames.size()}}}}}},
                     {"buffers", {buffer}},
                     {"bufferViews", b.views},
                     {"accessors", b.accessors}};
  asset.json = gltf.dump();
  asset.bin = std::move(b.bin);
  return asset;
}

std::vector<std::uint8_t> glb_bytes(const GltfAsset& asset) {
  std::string json = asset.json;
  while (json.size() % 4 != 0) json.push_back(' ');
  std::vector<std::uint8_t> bin = asset.bin;
  while (bin.size() % 4 != 0) bin.push_back(0);
  const std::uint64_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
  if (total > 0xffffffffu)
    throw Error("glTF export: the asset is over 4 GiB, more than a GLB holds");
  std::vector<std::uint8_t> out;
  out.reserve(static_cast<std::size_t>(total));
  const auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  u32(0x46546C67u);  // "glTF"
  u32(2);
  u32(static_cast<std::uint32_t>(total));
  u32(static_cast<std::uint32_t>(json.size()));
  u32(0x4E4F534Au);  // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  if (!bin.empty()) {
    u32(static_cast<std::uint32_t>(bin.size()));
    u32(0x004E4942u);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

GltfStats run_gltf_export(const GltfExportJob& job) {
  const std::string output = job.output.string();
  const bool glb = ends_with(output, ".glb");
  if (!glb && !ends_with(output, ".gltf")) {
    throw UsageError("-o " + output + ": export writes a .glb (binary glTF) or a .gltf (JSON, " +
                     "its buffer in a .bin beside it)");
  }
  const std::unique_ptr<FrameSource> source = open_whole_source(job.input, job.codebook, std::cerr);
  const long total = static_cast<long>(source->available());
  const long last = job.last < 0 ? total : std::min(job.last, total);
  if (job.first >= last) {
    throw Error(job.input.string() + ": frames " + std::to_string(job.first) + ":" +
                (job.last < 0 ? std::string() : std::to_string(job.last)) + " select nothing of " +
                std::to_string(total) + " frames");
  }
  std::vector<FapFrame> frames(static_cast<std::size_t>(last - job.first));
  FrameInfo info;
  UnidirectionalWarning unidirectional;
  for (long k = job.first; k < last; ++k) {
    FapFrame& frame = frames[static_cast<std::size_t>(k - job.first)];
    source->get(static_cast<std::size_t>(k), &frame, &info);
    const std::string warning = unidirectional.check(frame, job.input.string());
    if (!warning.empty()) std::cerr << "fapx: warning: " << warning << "\n";
  }
  const bool candide = job.face != "default";
  const std::unique_ptr<Face> face = candide ? load_candide3(job.face) : make_default_face();
  GltfOptions options;
  options.name = job.output.stem().string();
  options.double_sided = candide;  // an open surface whose winding the file does not promise
  std::filesystem::path bin_path;
  if (!glb) {
    bin_path = job.output;
    bin_path.replace_extension(".bin");
    options.buffer_uri = bin_path.filename().string();
  }
  const GltfAsset asset =
      build_gltf(*face, measure_linearity(*face), frames, source->fps(), options);
  if (glb) {
    write_bytes_atomically(job.output, glb_bytes(asset));
  } else {
    write_bytes_atomically(bin_path, asset.bin);
    write_file_atomically(job.output, [&](std::ostream& out) { out << asset.json; });
  }
  return asset.stats;
}

}  // namespace fapx

// The part every face made of one mesh shares: the neutral mesh, its feature points and
// the FAPU computed from them, and the per-FAP units that deformation applies. A face
// builds these in its constructor and writes only its own deform(). Owner: player/face/.
// Internal to fapx_face.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "player/face/face.h"
#include "player/face/fap_units.h"

namespace fapx {

class MeshFace : public Face {
 public:
  const Mesh& neutral() const final { return neutral_; }
  const std::map<std::string, Eigen::Vector3f>& feature_points() const final {
    return feature_points_;
  }
  const std::map<std::string, std::uint32_t>& feature_vertices() const final {
    return feature_vertices_;
  }
  const FapuValues& fapu() const final { return fapu_; }

 protected:
  Mesh neutral_;
  std::map<std::string, Eigen::Vector3f> feature_points_;
  std::map<std::string, std::uint32_t> feature_vertices_;
  FapuValues fapu_;
  FapUnits units_;
};

}  // namespace fapx

// Draws one face under one set of FAPs, front, three-quarter and a close-up of the mouth,
// for looking at a deformation:
//   face_look OUT.png [--face candide3.wfm] [--size N] [--at POINT] FAP=VALUE ...
// (--at: the feature point the close-ups centre on, 2.2 unless given)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "player/face/face.h"
#include "player/face/pattern_grid.h"
#include "player/face/visual_model.h"
#include "player/image.h"
#include "player/raster/renderer.h"

namespace {

fapx::Image view(const fapx::Mesh& mesh, fapx::Camera camera, int size, float yaw, float zoom,
                 const Eigen::Vector3f& target) {
  const float distance = (camera.eye - camera.target).norm();
  camera.target = target;
  camera.eye = target + Eigen::Vector3f(distance * std::sin(yaw), 0.0f, distance * std::cos(yaw));
  camera.vertical_fov_degrees /= zoom;
  fapx::RenderOptions options;
  options.width = size;
  options.height = size;
  options.background = Eigen::Vector3f(0.0f, 1.0f, 0.0f);
  return fapx::render(mesh, camera, options);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: face_look OUT.png [--face candide3.wfm] [--size N] FAP=VALUE ...\n");
    return 2;
  }
  std::string face_path = "default";
  int size = 300;
  std::string at = "2.2";
  fapx::FapFrame frame;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--face" && i + 1 < argc) {
      face_path = argv[++i];
    } else if (a == "--at" && i + 1 < argc) {
      at = argv[++i];
    } else if (a == "--size" && i + 1 < argc) {
      size = std::atoi(argv[++i]);
    } else {
      const auto eq = a.find('=');
      frame.set(std::atoi(a.substr(0, eq).c_str()), std::atof(a.substr(eq + 1).c_str()));
    }
  }
  const auto face = fapx::make_face(face_path);
  fapx::Mesh mesh;
  face->deform(frame, mesh);
  const fapx::Camera camera = fapx::face_camera(*face);
  const Eigen::Vector3f mouth = face->feature_points().at(at);
  const std::vector<fapx::Image> images = {view(mesh, camera, size, 0.0f, 1.0f, camera.target),
                                           view(mesh, camera, size, 0.7f, 1.0f, camera.target),
                                           view(mesh, camera, size, 0.0f, 3.0f, mouth),
                                           view(mesh, camera, size, 0.6f, 3.0f, mouth)};
  fapx::Image out(4 * size, size);
  for (int k = 0; k < 4; ++k) {
    for (int y = 0; y < size; ++y)
      std::copy_n(images[k].pixel(0, y), 4 * size, out.pixel(k * size, y));
  }
  fapx::write_png(argv[1], out);
  return 0;
}

// What an error in FAPU looks like on a face: for each low-level FAP, how far each vertex of
// the face moves per FAPU, in millimetres, linearised about the neutral face. Defined in
// spec/measurement.md. The face library (player/face) builds it from a face; the codec and
// measure/ take it as plain data, so neither depends on the player.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/fap_table.h"

namespace fapx {

// One vertex that a FAP moves: its displacement per FAPU of that FAP, in millimetres.
struct VisualInfluence {
  std::uint32_t vertex = 0;  // index into the face's vertices
  float dx = 0, dy = 0, dz = 0;
};

struct VisualModel {
  std::string face;      // the face's name, for reports
  double es0_mm = 65.0;  // the face's ES0 (eye separation) taken as this many millimetres
  std::uint32_t vertex_count = 0;
  // Index fap - 1. FAPs 1 and 2 have none: they are expanded into low-level FAPs first.
  std::array<std::vector<VisualInfluence>, kFapCount> influence;

  bool empty() const { return vertex_count == 0; }

  // The longest displacement of one FAPU of `fap` over the vertices it moves, mm.
  double largest_displacement(int fap) const {
    double largest = 0;
    for (const VisualInfluence& v : influence[static_cast<std::size_t>(fap - 1)])
      largest = std::max(
          largest, std::sqrt(static_cast<double>(v.dx) * v.dx + static_cast<double>(v.dy) * v.dy +
                             static_cast<double>(v.dz) * v.dz));
    return largest;
  }
};

}  // namespace fapx

// Rounding shortcuts of the encoder's searches (region_search, packet_search): candidates
// only, never what the bitstream's levels are computed with (those use round_level()).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "codec/wire.h"

namespace fapx::codec {

// A rep_level candidate for value: rounded half away from zero, clamped to the input range.
inline std::int64_t fast_rep_candidate(double value) {
  const double limit = static_cast<double>(wire::kMaxInputLevel);
  const double x = std::clamp(value, -limit, limit);
  return static_cast<std::int64_t>(x + std::copysign(0.5, x));
}

// round_level() without its range check, for x already known in range: the same value
// (x + 0.5 and x - 0.5 round symmetrically), without a branch on the sign.
inline std::int64_t round_in_range(double x) {
  return static_cast<std::int64_t>(x + std::copysign(0.5, x));
}

}  // namespace fapx::codec

#include "codec/visual_bound.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <string>

#include "codec/int_coder.h"
#include "core/error.h"
#include "core/fap_table.h"

namespace fapx::codec {

int region_quant_for(const CodingParams& params, const VisualModel& model, double bound_mm) {
  std::vector<double> reach;  // per region FAP: QP x its largest displacement per FAPU, mm
  for (const RegionTable& region : params.regions) {
    for (const int fap : region.faps) {
      const double largest = model.largest_displacement(fap);
      if (largest > 0) reach.push_back(largest * fap_info(fap).quant_step);
    }
  }
  if (reach.empty() || !(bound_mm > 0) || !std::isfinite(bound_mm)) return 1;
  std::nth_element(reach.begin(), reach.begin() + static_cast<long>(reach.size() / 2), reach.end());
  const double median = reach[reach.size() / 2];
  const double quant = std::round(0.4 * bound_mm / median);
  return static_cast<int>(std::clamp(quant, 1.0, 31.0));
}

VisualBound::VisualBound(const CodingParams& params, const VisualModel& model, double bound_mm,
                         double lambda)
    : params_(&params), bound_mm_(bound_mm), lambda_q8_(lambda * 256.0) {
  if (!(bound_mm > 0) || !std::isfinite(bound_mm))
    throw Error("encode: --max-visual-error must be a positive number of millimetres");
  region_.resize(params.regions.size());
  std::size_t largest_region = 0;
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionTable& region = params.regions[k];
    RegionVertices& rv = region_[k];
    // The vertices the region's FAPs move, numbered in the order of first appearance.
    std::map<std::uint32_t, std::size_t> local;
    for (const int fap : region.faps) {
      for (const VisualInfluence& v : model.influence[fap_index(fap)]) {
        if (v.vertex >= model.vertex_count)
          throw Error("visual model of " + model.face + ": FAP " + std::to_string(fap) +
                      " moves vertex " + std::to_string(v.vertex) + " of " +
                      std::to_string(model.vertex_count));
        local.emplace(v.vertex, local.size());
      }
    }
    rv.vertices = local.size();
    rv.w.assign(region.faps.size() * 3 * rv.vertices, 0.0f);
    rv.largest.assign(region.faps.size(), 0.0);
    for (std::size_t j = 0; j < region.faps.size(); ++j) {
      float* w = &rv.w[j * 3 * rv.vertices];
      for (const VisualInfluence& v : model.influence[fap_index(region.faps[j])]) {
        const std::size_t at = local.at(v.vertex);
        w[at] += v.dx;
        w[rv.vertices + at] += v.dy;
        w[2 * rv.vertices + at] += v.dz;
      }
      for (std::size_t at = 0; at < rv.vertices; ++at) {
        const double x = w[at], y = w[rv.vertices + at], z = w[2 * rv.vertices + at];
        rv.largest[j] = std::max(rv.largest[j], std::sqrt(x * x + y * y + z * z));
      }
    }
    largest_region = std::max(largest_region, rv.vertices);
  }
  d_.assign(3 * largest_region, 0.0);
}

double VisualBound::worst_of(const RegionVertices& rv, std::size_t& vertex) const {
  const std::size_t n = rv.vertices;
  double worst = 0;
  vertex = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const double x = d_[v], y = d_[n + v], z = d_[2 * n + v];
    const double length2 = x * x + y * y + z * z;
    if (length2 > worst) {
      worst = length2;
      vertex = v;
    }
  }
  return std::sqrt(worst);
}

double VisualBound::region_error_mm(std::size_t k, const std::bitset<kFapCount>& mask,
                                    const std::array<double, kFapCount>& error_fapu) const {
  const RegionTable& region = params_->regions[k];
  const RegionVertices& rv = region_[k];
  const std::size_t n = rv.vertices;
  std::vector<double> d(3 * n, 0.0);
  for (std::size_t j = 0; j < region.faps.size(); ++j) {
    const std::size_t i = region.index[j];
    if (!mask.test(i) || error_fapu[i] == 0) continue;
    const float* w = &rv.w[j * 3 * n];
    for (std::size_t a = 0; a < 3 * n; ++a) d[a] += error_fapu[i] * w[a];
  }
  double worst = 0;
  for (std::size_t v = 0; v < n; ++v)
    worst = std::max(worst, d[v] * d[v] + d[n + v] * d[n + v] + d[2 * n + v] * d[2 * n + v]);
  return std::sqrt(worst);
}

bool VisualBound::residual_for(const CodingState& state, std::size_t k, const SearchInput&,
                               const RegionSyntax& rs, bool temporal) {
  const RegionTable& region = params_->regions[k];
  const RegionVertices& rv = region_[k];
  const PatternTable& pattern = region.patterns[static_cast<std::size_t>(rs.pattern)];
  const std::size_t n = rv.vertices;
  const double rep = static_cast<double>(rs.rep);
  const double rep_motion = static_cast<double>(rs.rep - state.prev_rep[k]);
  // The mode's predictions (spec 8): the pattern's, or in temporal mode, for a FAP masked
  // in the previous frame, its previous level + the pattern's motion + its velocity.
  for (std::size_t m = 0; m < count_; ++m) {
    const std::size_t i = i_[m];
    const double ratio = pattern.ratio[j_[m]];
    std::int64_t prediction = 0;
    if (temporal && state.prev_mask.test(i)) {
      std::int64_t motion = 0;
      if (!round_level(ratio * rep_motion, motion)) return false;
      prediction = state.prev_level[i] + motion + velocity(state, i);
    } else if (!round_level(ratio * rep, prediction)) {
      return false;
    }
    base_[m] = prediction;
    level_[m] = prediction;
  }
  // The error on the face with no residual.
  std::fill(d_.begin(), d_.begin() + static_cast<std::ptrdiff_t>(3 * n), 0.0);
  for (std::size_t m = 0; m < count_; ++m) {
    const double e = (static_cast<double>(level_[m]) - y_[m]) * step_[m];
    if (e == 0) continue;
    const float* w = &rv.w[j_[m] * 3 * n];
    for (std::size_t a = 0; a < 3 * n; ++a) d_[a] += e * w[a];
  }
  std::size_t vertex = 0;
  double worst = worst_of(rv, vertex);
  // Greedy: while a vertex is beyond the bound, set to its target the FAP that brings the
  // worst vertex closest to where the input puts it; when none brings it closer, every FAP
  // not yet at its target.
  std::array<bool, kFapCount> at_target{};
  for (std::size_t m = 0; m < count_; ++m) at_target[m] = level_[m] == target_[m];
  auto correct = [&](std::size_t m) {
    const double delta = static_cast<double>(target_[m] - level_[m]) * step_[m];
    const float* w = &rv.w[j_[m] * 3 * n];
    for (std::size_t a = 0; a < 3 * n; ++a) d_[a] += delta * w[a];
    level_[m] = target_[m];
    at_target[m] = true;
  };
  // The residual models the mode codes with, for the bits of each move.
  const std::size_t which = temporal ? 1 : 0;
  auto residual_bits = [&](std::size_t m, std::int64_t level) {
    const std::size_t i = i_[m];
    return static_cast<double>(int_cost_q8(
        state.models.residual[model_slot(i)][which][state.prev_delta_ctx[i]], level - base_[m]));
  };
  while (worst > bound_mm_) {
    const double x = d_[vertex], y = d_[n + vertex], z = d_[2 * n + vertex];
    const double length = std::sqrt(x * x + y * y + z * z);
    // The move that takes the worst vertex furthest toward the input per bit it costs.
    std::size_t best = count_;
    double best_score = 0;
    for (std::size_t m = 0; m < count_; ++m) {
      if (at_target[m]) continue;
      const double delta = static_cast<double>(target_[m] - level_[m]) * step_[m];
      const float* w = &rv.w[j_[m] * 3 * n];
      const double nx = x + delta * w[vertex], ny = y + delta * w[n + vertex],
                   nz = z + delta * w[2 * n + vertex];
      const double gain = length - std::sqrt(nx * nx + ny * ny + nz * nz);
      if (!(gain > 0)) continue;
      const double bits = std::max(residual_bits(m, target_[m]) - residual_bits(m, level_[m]), 0.0);
      const double score = gain / (bits + 64.0);
      if (score > best_score) {
        best_score = score;
        best = m;
      }
    }
    if (best == count_) {
      bool any = false;
      for (std::size_t m = 0; m < count_; ++m) {
        if (at_target[m]) continue;
        correct(m);
        any = true;
      }
      worst = worst_of(rv, vertex);
      if (!any) break;  // the quantised input itself is beyond the bound
      continue;
    }
    correct(best);
    worst = worst_of(rv, vertex);
  }
  // Then as little residual as keeps the bound: each residual in turn, the largest first,
  // tried at 0 and at the largest magnitude of each smaller class of int() (spec 5.3: the
  // bits grow with the class, not within it), the first that keeps the bound taken.
  if (worst <= bound_mm_) {
    std::array<std::size_t, kFapCount> by_size{};
    for (std::size_t m = 0; m < count_; ++m) by_size[m] = m;
    auto magnitude = [&](std::size_t m) {
      const std::int64_t r = level_[m] - base_[m];
      return r < 0 ? -r : r;
    };
    std::stable_sort(by_size.begin(), by_size.begin() + static_cast<std::ptrdiff_t>(count_),
                     [&](std::size_t a, std::size_t b) { return magnitude(a) > magnitude(b); });
    for (std::size_t q = 0; q < count_; ++q) {
      const std::size_t m = by_size[q];
      const std::int64_t r = level_[m] - base_[m];
      if (r == 0) continue;
      const std::int64_t size = r < 0 ? -r : r;
      const std::int64_t sign = r < 0 ? -1 : 1;
      const float* w = &rv.w[j_[m] * 3 * n];
      const std::int64_t kept_level = level_[m];
      // 0, 1, 3, 7, ...: the largest magnitude of each class below |r|'s.
      for (std::int64_t smaller = 0; smaller < size && smaller < (std::int64_t{1} << 40);
           smaller = 2 * smaller + 1) {
        if (std::bit_width(static_cast<std::uint64_t>(smaller)) >=
            std::bit_width(static_cast<std::uint64_t>(size)))
          break;  // the same class as r: no fewer bits
        const std::int64_t trial = base_[m] + sign * smaller;
        const double delta = static_cast<double>(trial - kept_level) * step_[m];
        // The trial's worst vertex, d_ left as it is until the trial is taken; the first
        // vertex beyond the bound ends it.
        const double bound2 = bound_mm_ * bound_mm_;
        bool within = true;
        for (std::size_t v = 0; v < n && within; ++v) {
          const double x = d_[v] + delta * w[v], y = d_[n + v] + delta * w[n + v],
                       z = d_[2 * n + v] + delta * w[2 * n + v];
          within = x * x + y * y + z * z <= bound2;
        }
        if (within) {
          for (std::size_t a = 0; a < 3 * n; ++a) d_[a] += delta * w[a];
          level_[m] = trial;
          break;
        }
      }
    }
    worst = worst_of(rv, vertex);
  }
  // Its price: mode bits, residual bits and lambda x distortion, as the searches price.
  const RegionModels& rm = state.models.region[k];
  const auto ctx = static_cast<std::size_t>(state.prev_mode[k] + 1);
  std::uint64_t bits = bit_cost_q8(rm.mode_coded[ctx], 1);
  if (state.have_prev) bits += bit_cost_q8(rm.mode_temporal[ctx], temporal ? 1 : 0);
  double distortion = 0;
  for (std::size_t m = 0; m < count_; ++m) {
    const std::size_t i = i_[m];
    residual_[m] = level_[m] - base_[m];
    bits += int_cost_q8(state.models.residual[model_slot(i)][which][state.prev_delta_ctx[i]],
                        residual_[m]);
    distortion += std::fabs(static_cast<double>(level_[m]) - y_[m]) * step_[m];
  }
  cost_q8_ = bits + static_cast<std::uint64_t>(distortion * lambda_q8_);
  error_mm_ = worst;
  return true;
}

void VisualBound::load(std::size_t k, const SearchInput& in) {
  const RegionTable& region = params_->regions[k];
  count_ = 0;
  for (std::size_t j = 0; j < region.faps.size(); ++j) {
    const std::size_t i = region.index[j];
    if (!in.mask->test(i)) continue;
    j_[count_] = j;
    i_[count_] = i;
    target_[count_] = (*in.target)[i];
    y_[count_] = (*in.scaled)[i];
    step_[count_] = params_->step[i];
    ++count_;
  }
}

bool VisualBound::none_error(std::size_t k, int pattern_index, std::int64_t rep, double& error) {
  const RegionTable& region = params_->regions[k];
  const RegionVertices& rv = region_[k];
  const PatternTable& pattern = region.patterns[static_cast<std::size_t>(pattern_index)];
  const std::size_t n = rv.vertices;
  // A cheap test first: the sum of |error| x the FAP's largest displacement bounds the
  // worst vertex; the vertices are summed only when it is beyond the bound.
  double screen = 0;
  for (std::size_t m = 0; m < count_; ++m) {
    std::int64_t prediction = 0;
    if (!round_level(pattern.ratio[j_[m]] * static_cast<double>(rep), prediction)) return false;
    base_[m] = prediction;
    screen += std::fabs((static_cast<double>(prediction) - y_[m]) * step_[m]) * rv.largest[j_[m]];
  }
  if (screen <= bound_mm_) {
    error = screen;
    return true;
  }
  std::fill(d_.begin(), d_.begin() + static_cast<std::ptrdiff_t>(3 * n), 0.0);
  for (std::size_t m = 0; m < count_; ++m) {
    const double e = (static_cast<double>(base_[m]) - y_[m]) * step_[m];
    if (e == 0) continue;
    const float* w = &rv.w[j_[m] * 3 * n];
    for (std::size_t a = 0; a < 3 * n; ++a) d_[a] += e * w[a];
  }
  std::size_t vertex = 0;
  error = worst_of(rv, vertex);
  return true;
}

bool VisualBound::search_price_q8(std::size_t k, const SearchInput& in, int pattern,
                                  std::int64_t rep, double& price_q8) {
  price_q8 = 0;
  load(k, in);
  if (count_ == 0 || region_[k].vertices == 0) return true;
  double error = 0;
  if (!none_error(k, pattern, rep, error)) return false;
  if (error <= bound_mm_) return true;
  double none_distortion = 0;
  for (std::size_t m = 0; m < count_; ++m)
    none_distortion += std::fabs(static_cast<double>(base_[m]) - y_[m]) * step_[m];
  if (fresh_.prev_mode.size() != params_->regions.size()) {
    fresh_.reset(*params_);
    std::fill(fresh_.prev_mode.begin(), fresh_.prev_mode.end(), wire::kResidualNone);
  }
  const RegionSyntax rs{true, pattern, rep, wire::kResidualNone};
  if (!residual_for(fresh_, k, in, rs, false)) return false;
  price_q8 = std::max(0.0, static_cast<double>(cost_q8_) - none_distortion * lambda_q8_);
  return true;
}

double VisualBound::carry(const CodingState& state, std::size_t k, const SearchInput& in,
                          RegionSyntax& rs, std::array<std::int64_t, kFapCount>& coded) {
  const RegionVertices& rv = region_[k];
  load(k, in);
  rs.mode = wire::kResidualNone;
  for (std::size_t m = 0; m < count_; ++m) coded[i_[m]] = 0;
  if (count_ == 0 || rv.vertices == 0) return 0;
  // Mode none: the pattern's prediction as it is (the residual_for() of spatial mode before
  // its first correction).
  double none_error_mm = 0;
  if (!none_error(k, rs.pattern, rs.rep, none_error_mm))
    return 0;  // not codable in any mode: left to the encoder's range check
  if (none_error_mm <= bound_mm_) return none_error_mm;
  // Beyond the bound: the cheaper of the spatial and (inter frames) temporal residuals.
  bool have = false;
  std::uint64_t best_cost = 0;
  double best_error = none_error_mm;
  std::array<std::int64_t, kFapCount> best{};
  int best_mode = wire::kResidualNone;
  for (const bool temporal : {false, true}) {
    if (temporal && !state.have_prev) continue;
    if (!residual_for(state, k, in, rs, temporal)) continue;
    // Within the bound first, then the price (the first of equals: spatial); outside it
    // (the quantised input itself is not within), the smaller error, then the price.
    const bool within = error_mm_ <= bound_mm_;
    const bool best_within = best_error <= bound_mm_;
    bool better = !have;
    if (have && within != best_within)
      better = within;
    else if (have && within)
      better = cost_q8_ < best_cost;
    else if (have)
      better = error_mm_ < best_error || (error_mm_ == best_error && cost_q8_ < best_cost);
    if (!better) continue;
    have = true;
    best_cost = cost_q8_;
    best_error = error_mm_;
    best = residual_;
    best_mode = temporal ? wire::kResidualTemporal : wire::kResidualSpatial;
  }
  if (!have) return none_error_mm;
  rs.mode = best_mode;
  for (std::size_t m = 0; m < count_; ++m) coded[i_[m]] = best[m];
  ++regions_with_residual_;
  return best_error;
}

}  // namespace fapx::codec

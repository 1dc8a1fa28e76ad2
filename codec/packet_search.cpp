#include "codec/packet_search.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "codec/region_search.h"
#include "codec/search_rounding.h"

namespace fapx::codec {

namespace {

// The decayed error sum of the rep_level velocity (spec/bitstream.md, "Velocity"), as
// advance_state() keeps it: the packet search follows the prediction along every path.
// The sum stays below 4 x 2^20, so 32 bits hold it exactly.
inline void track_rep_error(std::uint32_t& sum, std::int64_t error) {
  const std::uint64_t magnitude =
      error < 0 ? 0 - static_cast<std::uint64_t>(error) : static_cast<std::uint64_t>(error);
  sum = static_cast<std::uint32_t>(sum - (sum >> 2) + std::min<std::uint64_t>(magnitude, 1u << 20));
}

}  // namespace

// Distortions of the (pattern, rep) pairs of one frame and region, priced once each. A
// slot is used when its stamp is the current one, so starting a frame costs nothing.
class PacketSearch::DistortionCache {
 public:
  void clear() {
    if (++stamp_ == 0) {
      used_.fill(0);
      stamp_ = 1;
    }
  }
  // The slot of (pattern, rep): found (its value is there) or the free one to store into.
  std::size_t slot(int pattern, std::int64_t rep, bool& found) const {
    std::size_t s = slot_of(pattern, rep);
    for (std::size_t n = 0; n < kSlots; ++n, s = (s + 1) % kSlots) {
      if (used_[s] != stamp_) break;
      if (pattern_[s] == pattern && rep_[s] == rep) {
        found = true;
        return s;
      }
    }
    found = false;
    return s;
  }
  double value(std::size_t s) const { return value_[s]; }
  // valid: false when the pair cannot be coded (a level out of range).
  bool valid(std::size_t s) const { return valid_[s]; }
  void store(std::size_t s, int pattern, std::int64_t rep, bool valid, double value) {
    if (used_[s] == stamp_) return;  // full (never with the few pairs of a frame)
    used_[s] = stamp_;
    pattern_[s] = pattern;
    rep_[s] = rep;
    valid_[s] = valid;
    value_[s] = value;
  }

 private:
  static constexpr std::size_t kSlots = 256;
  static std::size_t slot_of(int pattern, std::int64_t rep) {
    const auto h = static_cast<std::uint64_t>(rep) * 0x9E3779B97F4A7C15ull +
                   static_cast<std::uint64_t>(pattern) * 0xC2B2AE3D27D4EB4Full;
    return static_cast<std::size_t>(h >> 56);
  }
  std::uint32_t stamp_ = 0;
  std::array<std::uint32_t, kSlots> used_{};
  std::array<int, kSlots> pattern_{};
  std::array<std::int64_t, kSlots> rep_{};
  std::array<bool, kSlots> valid_{};
  std::array<double, kSlots> value_{};
};

PacketSearch::PacketSearch(const CodingParams& params, double patterns_only_lambda,
                           std::size_t beam)
    : params_(&params),
      lambda_q8_(patterns_only_lambda * 256.0),
      beam_(std::max<std::size_t>(beam, 1)),
      start_(1),
      cache_(std::make_unique<DistortionCache>()) {
  // The prices never change (the models as every packet starts them): tabled once.
  pattern_cost_.resize(params.regions.size());
  delta_cost_.resize(params.regions.size());
  delta_floor_.resize(params.regions.size());
  rep_fap_index_.resize(params.regions.size());
  for (std::size_t k = 0; k < params.regions.size(); ++k) {
    const RegionTable& region = params.regions[k];
    const RegionModels& models = params.initial.region[k];
    const std::size_t n = region.patterns.size();
    if (n == 0) continue;
    pattern_cost_[k].resize((n + 1) * n);
    for (std::size_t prev = 0; prev <= n; ++prev)
      for (std::size_t p = 0; p < n; ++p)
        pattern_cost_[k][prev * n + p] =
            pattern_index_cost_q8(models, region, static_cast<int>(prev), static_cast<int>(p));
    for (std::int64_t v = -kDeltaTable; v <= kDeltaTable; ++v)
      delta_cost_[k][static_cast<std::size_t>(v + kDeltaTable)] = int_cost_q8(models.rep_delta, v);
    delta_floor_[k] = int_cost_floor_q8(models.rep_delta);
    rep_fap_index_[k].resize(n);
    for (std::size_t p = 0; p < n; ++p)
      rep_fap_index_[k][p] = fap_index(region.patterns[p].rep_fap);
  }
}

PacketSearch::~PacketSearch() = default;

void PacketSearch::add_frame(const std::bitset<kFapCount>& mask,
                             const std::array<double, kFapCount>& scaled,
                             const std::array<std::int64_t, kFapCount>& target) {
  if (frame_.size() <= frames_) frame_.emplace_back();
  FrameRecord& f = frame_[frames_++];
  f.mask = mask;
  f.scaled = scaled;
  f.target = target;
  f.choice.assign(params_->regions.size(), RegionSyntax{});
  f.predicted.assign(params_->regions.size(), 0);
}

void PacketSearch::solve() {
  for (std::size_t k = 0; k < params_->regions.size(); ++k) solve_region(k);
}

void PacketSearch::solve_region(std::size_t k) {
  const RegionTable& region = params_->regions[k];
  const std::size_t patterns = region.patterns.size();
  if (patterns == 0) return;
  const RegionModels& models = params_->initial.region[k];
  active_frames_.clear();
  if (paths_.size() < frames_) paths_.resize(frames_);
  DistortionCache& cache = *cache_;
  std::array<double, wire::kMaxPatternsPerRegion> num{}, den{}, error{}, max_ratio{};
  std::array<std::size_t, kFapCount> fap_j{};
  std::array<double, kFapCount> y{}, step{};
  // Per pattern, its ratios of the masked FAPs in order: [pattern x count + c].
  gathered_ratio_.resize(patterns * region.faps.size());
  const double limit = static_cast<double>(wire::kMaxLevel);
  const std::vector<std::size_t>& rep_fap_index = rep_fap_index_[k];
  for (std::size_t t = 0; t < frames_; ++t) {
    const FrameRecord& f = frame_[t];
    if (!region_active(region, f.mask)) continue;
    const std::size_t layer = active_frames_.size();
    const std::vector<Path>& from = layer == 0 ? start_ : paths_[layer - 1];
    const bool intra = t == 0;
    // No rep_level costs less than this (intra: no floor kept).
    const std::uint32_t rep_floor = intra ? 0 : delta_floor_[k];
    const std::uint32_t* pattern_costs = pattern_cost_[k].data();

    std::size_t count = 0;
    double sum_y2 = 0;
    for (std::size_t j = 0; j < region.faps.size(); ++j) {
      const std::size_t i = fap_index(region.faps[j]);
      if (!f.mask.test(i)) continue;
      fap_j[count] = j;
      y[count] = f.scaled[i];
      step[count] = params_->step[i];
      sum_y2 += y[count] * y[count];
      ++count;
    }
    // Projections on every pattern; the three of least error are tried on every path.
    std::array<int, 3> top{-1, -1, -1};
    for (std::size_t p = 0; p < patterns; ++p) {
      const std::vector<double>& ratio = region.patterns[p].ratio;
      double* gathered = &gathered_ratio_[p * count];
      double a = 0, b = 0, m = 0;
      for (std::size_t c = 0; c < count; ++c) {
        const double r = ratio[fap_j[c]];
        gathered[c] = r;
        a += r * y[c];
        b += r * r;
        m = std::max(m, std::fabs(r));
      }
      num[p] = a;
      den[p] = b;
      max_ratio[p] = m;
      error[p] = b > 0 ? sum_y2 - a * a / b : sum_y2;
      int candidate = static_cast<int>(p);
      for (int& slot : top) {
        if (slot < 0 ||
            error[static_cast<std::size_t>(candidate)] < error[static_cast<std::size_t>(slot)])
          std::swap(slot, candidate);
        if (candidate < 0) break;
      }
    }
    cache.clear();
    auto distortion = [&](std::size_t pu, double rep_d, double& value) {
      const double* ratio = &gathered_ratio_[pu * count];
      double d = 0;
      if (max_ratio[pu] * std::fabs(rep_d) < limit) {
        for (std::size_t c = 0; c < count; ++c)
          d += std::fabs(y[c] - static_cast<double>(round_in_range(ratio[c] * rep_d))) * step[c];
      } else {
        for (std::size_t c = 0; c < count; ++c) {
          std::int64_t level = 0;
          if (!round_level(ratio[c] * rep_d, level)) return false;
          d += std::fabs(y[c] - static_cast<double>(level)) * step[c];
        }
      }
      value = d * lambda_q8_;
      return true;
    };

    // The cheapest paths, one per (pattern, rep, velocity) state, in order of price (the
    // first found among equals first).
    std::vector<Path>& kept = paths_[layer];
    kept.clear();
    // Whether a path of price cost would be kept: below the worst kept when the beam is
    // full. Every price below only grows from a bound, so a bound that fails prunes.
    // Candidates are numbered in the order of a plain loop over paths, patterns and reps
    // (order = path x 32 + pattern slot x 8 + rep slot), and kept in order of (price,
    // number): the first found among equal prices first. The kept set and its order are
    // then the same whatever order the candidates are priced in, so the likely cheapest
    // are priced first, and their price prunes the rest sooner.
    auto before = [](double cost, std::uint32_t order, const Path& q) {
      return cost < q.cost || (cost == q.cost && order < q.order);
    };
    // Whether a candidate of price cost (or of a bound of it) could be kept.
    // The worst kept path's price and number once the beam is full (until then +inf).
    double worst_cost = std::numeric_limits<double>::infinity();
    std::uint32_t worst_order = UINT32_MAX;
    auto could_keep = [&](double cost, std::uint32_t order) {
      return cost < worst_cost || (cost == worst_cost && order < worst_order);
    };
    // next (could_keep holds) replaces its state's kept path when it comes before it, else
    // takes its place in order, the worst of a full beam dropped: the paths after it move
    // down by one, up to the replaced or dropped one.
    auto offer = [&](const Path& next) {
      std::size_t end = kept.size();  // the slot freed: the replaced path's, or a new one
      for (std::size_t q = 0; q < kept.size(); ++q) {
        const Path& other = kept[q];
        if (other.rep != next.rep || other.pattern != next.pattern ||
            other.last_change != next.last_change || other.have_change != next.have_change)
          continue;
        if (!before(next.cost, next.order, other)) return;
        end = q;
        break;
      }
      if (end == kept.size()) {
        if (kept.size() < beam_)
          kept.emplace_back();
        else
          end = kept.size() - 1;
      }
      std::size_t at = end;
      while (at > 0 && before(next.cost, next.order, kept[at - 1])) {
        kept[at] = kept[at - 1];
        --at;
      }
      kept[at] = next;
      if (kept.size() == beam_) {
        worst_cost = kept.back().cost;
        worst_order = kept.back().order;
      }
    };
    // Path h of the previous frame continued with (pattern, rep) at a total price of cost,
    // its velocity state carried as advance_state() carries the coder's.
    auto extend = [&](std::size_t h, int pattern, std::int64_t rep, double cost,
                      std::uint32_t order) {
      const Path& path = from[h];
      Path next = path;
      next.cost = cost;
      next.order = order;
      next.pattern = pattern;
      next.rep = rep;
      next.predicted = path.rep + rep_velocity_of(path);
      next.parent = static_cast<std::uint32_t>(h);
      if (!intra && path.pattern >= 0) {
        const std::int64_t change = rep - path.rep;
        track_rep_error(next.err_hold, change);
        if (path.have_change) track_rep_error(next.err_velocity, change - path.last_change);
        next.last_change = change;
        next.have_change = true;
      }
      return next;
    };
    // The patterns tried on path h: the three best projections and the path's own.
    auto tried_of = [&](const Path& path) {
      std::array<int, 4> tried{top[0], top[1], top[2], -1};
      if (path.pattern >= 0 && std::find(top.begin(), top.end(), path.pattern) == top.end())
        tried[3] = path.pattern;
      return tried;
    };
    // Prices the reps of pattern slot s on path h.
    auto expand = [&](std::size_t h, std::size_t s, int p) {
      const Path& path = from[h];
      const auto order0 = static_cast<std::uint32_t>(h * 32 + s * 8);
      const auto pu = static_cast<std::size_t>(p);
      const std::uint32_t pattern_cost =
          pattern_costs[static_cast<std::size_t>(path.pattern + 1) * patterns + pu];
      const double base = path.cost + pattern_cost;
      if (!could_keep(base + rep_floor, order0)) return;
      const std::int64_t predicted = path.rep + rep_velocity_of(path);
      const double projected = den[pu] > 0 ? num[pu] / den[pu] : static_cast<double>(path.rep);
      std::array<std::int64_t, 8> reps{};
      std::size_t rep_count = 0;
      reps[rep_count++] = fast_rep_candidate(projected);
      if (!intra) {
        reps[rep_count++] = predicted;
        reps[rep_count++] = path.rep;
      }
      const std::size_t rep_i = rep_fap_index[pu];
      if (f.mask.test(rep_i)) reps[rep_count++] = f.target[rep_i];
      // Half way from the prediction to the projection (1/4 and 3/4 too, as frame by
      // frame, measured: no better rate at the same error, 20% slower).
      if (!intra)
        reps[rep_count++] = fast_rep_candidate(0.5 * (static_cast<double>(predicted) + projected));
      for (std::size_t r = 0; r < rep_count; ++r) {
        const std::int64_t rep = reps[r];
        if (std::find(reps.begin(), reps.begin() + static_cast<long>(r), rep) !=
            reps.begin() + static_cast<long>(r))
          continue;
        const auto order = static_cast<std::uint32_t>(order0 + r);
        const std::int64_t delta = rep - predicted;
        const std::uint32_t rep_cost =
            intra ? int_cost_q8(models.rep_intra[pu], rep)
            : delta >= -kDeltaTable && delta <= kDeltaTable
                ? delta_cost_[k][static_cast<std::size_t>(delta + kDeltaTable)]
                : int_cost_q8(models.rep_delta, delta);
        const double bits = base + rep_cost;
        if (!could_keep(bits, order)) continue;
        bool found = false;
        const std::size_t slot = cache.slot(p, rep, found);
        double d = 0;
        if (found) {
          if (!cache.valid(slot)) continue;
          d = cache.value(slot);
        } else {
          const bool valid = distortion(pu, static_cast<double>(rep), d);
          cache.store(slot, p, rep, valid, d);
          if (!valid) continue;
        }
        if (!could_keep(bits + d, order)) continue;
        offer(extend(h, p, rep, bits + d, order));
      }
    };
    // First every path with its own pattern (most paths go on as they are: switching
    // costs bits), then the rest.
    for (std::size_t h = 0; h < from.size(); ++h) {
      const Path& path = from[h];
      if (path.pattern < 0) continue;
      const std::array<int, 4> tried = tried_of(path);
      for (std::size_t s = 0; s < tried.size(); ++s)
        if (tried[s] == path.pattern) expand(h, s, tried[s]);
    }
    for (std::size_t h = 0; h < from.size(); ++h) {
      const Path& path = from[h];
      // The paths come in order of price, and no extension costs less than its path.
      if (!could_keep(path.cost, static_cast<std::uint32_t>(h * 32))) break;
      const std::array<int, 4> tried = tried_of(path);
      for (std::size_t s = 0; s < tried.size(); ++s)
        if (tried[s] >= 0 && tried[s] != path.pattern) expand(h, s, tried[s]);
    }
    if (kept.empty()) {
      // Every prediction overflowed (an extreme codebook): rep 0 predicts 0 everywhere.
      for (std::size_t h = 0; h < from.size(); ++h) {
        const auto order = static_cast<std::uint32_t>(h * 32);
        if (could_keep(from[h].cost, order)) offer(extend(h, 0, 0, from[h].cost, order));
      }
    }
    active_frames_.push_back(t);
  }
  // Back along the cheapest path.
  std::uint32_t index = 0;
  for (std::size_t layer = active_frames_.size(); layer-- > 0;) {
    const Path& path = paths_[layer][index];
    frame_[active_frames_[layer]].choice[k] =
        RegionSyntax{true, path.pattern, path.rep, wire::kResidualNone};
    frame_[active_frames_[layer]].predicted[k] = path.predicted;
    index = path.parent;
  }
}

}  // namespace fapx::codec

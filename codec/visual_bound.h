// The visual bound of patterns-only streams (docs/codec-measurements.md, "Encoder
// decisions"; spec/bitstream.md 11.1): once the search has chosen a region's pattern and
// rep_level, the region's error is looked at on the face (core/visual_model.h), and a region
// that leaves a vertex further than the bound from where the input puts it gets the residual
// it needs, the cheapest in bits + lambda x distortion that brings it within the bound. The
// bound holds for the whole face in the linear model, not only region by region: regions
// move shared vertices (upper_lip, corner_lip and jaw all move the mouth's), so each frame
// keeps the error that the regions already carried leave at each vertex (with the plain
// FAPs' rounding; head rotation, 48-50, stays outside the bound), and each region is held
// to the bound both on its own error and on its error plus that one. Where the frame's
// error so far and the region's own rounding (its FAPs at their quantised input) already
// take a vertex beyond the bound, the sum there is held to no more than that: so the whole
// face is within the bound or beyond it by no more than the input's rounding to the steps.
// The codec takes the face's displacements as plain data: it does not know the face.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <utility>
#include <vector>

#include "codec/frame_syntax.h"
#include "codec/region_search.h"
#include "core/visual_model.h"

namespace fapx::codec {

// The quantiser of the region FAPs of a visually bounded stream (bitstream 2.3
// region_quant) for a bound of bound_mm on the model's face: the one at which half a step of
// the median region FAP moves its worst vertex by a fifth of the bound,
// round(0.4 x bound_mm / m), m the median over the FAPs the regions of params own of QP x
// their largest displacement per FAPU (mm), in 1..31 (spec/bitstream.md 11.1). On the
// default face m = 0.036 mm: 1 mm gives 11.
int region_quant_for(const CodingParams& params, const VisualModel& model, double bound_mm);

class VisualBound {
 public:
  // bound_mm: the largest vertex error of the face (FAPs 48-50 aside), in millimetres on the
  // model's face.
  // lambda: bits per FAPU of absolute error (EncodeOptions::patterns_only_lambda).
  VisualBound(const CodingParams& params, const VisualModel& model, double bound_mm, double lambda);

  double bound_mm() const { return bound_mm_; }

  // The worst vertex error of region k, in mm, for the errors error_fapu[i] (decoded minus
  // input, FAPU) of the masked FAPs of the region: max over the face's vertices of the
  // length of sum_i error_i x displacement_i(vertex).
  double region_error_mm(std::size_t k, const std::bitset<kFapCount>& mask,
                         const std::array<double, kFapCount>& error_fapu) const;

  // Starts a frame: forgets the regions carried so far and takes the error the frame's plain
  // FAPs leave (their rounding to the step, `in` as quantised), head rotation aside. Called
  // before the frame's first carry().
  void begin_frame(const SearchInput& in);

  // Active region k of the frame being coded with the models and state of `state`, its
  // pattern and rep_level chosen in rs (mode none), called for the frame's regions in
  // codebook order after begin_frame(): keeps mode none when, at each of the region's
  // vertices, its error is within the bound and so is its error plus the error that the
  // frame's earlier regions and plain FAPs leave there (or, where those and the region's own
  // rounding already take the vertex beyond the bound, no further than their sum); else sets
  // rs.mode and the residuals coded[i] of the region's masked FAPs to the cheapest residual
  // (bits + lambda x distortion) that brings it within (or, when even the quantised input
  // does not, the mode closest to it). Then adds the region's error as it will decode to
  // the frame's. Returns the worst vertex of the sum over the region's vertices (at most it,
  // when mode none is well within).
  double carry(const CodingState& state, std::size_t k, const SearchInput& in, RegionSyntax& rs,
               std::array<std::int64_t, kFapCount>& coded);

  // For the packet search (codec/packet_search.h), which chooses pattern and rep_level
  // jointly with the residual the bound will need: what candidate (pattern, rep) of active
  // region k in a frame `in` adds to its price, in 1/256 bit. 0 when the region is within the
  // bound as pattern + rep; else the price of the spatial residual that brings it within (as
  // carry() prices it: the residual_coded bit after a region of mode none, the residual bits
  // and lambda x distortion, with the models every packet starts with), less the lambda x
  // distortion the search already counts, and never below 0 (so that the search's bounds on
  // prices stay bounds). Returns false when a prediction is out of range. An estimate: it
  // prices the region alone, as if no other region of the frame left error at its vertices
  // (the search decides frames before any is carried); carry() adds what the sum needs.
  bool search_price_q8(std::size_t k, const SearchInput& in, int pattern, std::int64_t rep,
                       double& price_q8);

  // Regions that needed a residual since construction (benchmarks, tests).
  std::uint64_t regions_with_residual() const { return regions_with_residual_; }

 private:
  // One region's displacements, dense over the vertices its FAPs move: [j x 3 x vertices +
  // axis x vertices + v] for FAP j of the region (RegionTable::faps order).
  struct RegionVertices {
    std::size_t vertices = 0;
    std::vector<float> w;
    std::vector<double> largest;      // per FAP j: the largest displacement of one FAPU, mm
    std::vector<std::uint32_t> face;  // per vertex v: its index in the face
  };
  // The residual of one mode (spatial or temporal) for the region being carried, greedy:
  // returns false when a prediction is out of range.
  bool residual_for(const CodingState& state, std::size_t k, const SearchInput& in,
                    const RegionSyntax& rs, bool temporal);
  // The masked FAPs of region k in `in` into count_, j_, i_, target_, y_, step_.
  void load(std::size_t k, const SearchInput& in);
  // The error of mode none with pattern and rep into d_ (when the cheap screen does not
  // settle it): its worst vertex error and excess_of(), at most, false when a prediction is
  // out of range.
  bool none_error(std::size_t k, int pattern, std::int64_t rep, double& error, double& excess);
  // For the region's errors d_ (mm): how far its furthest vertex is beyond what is allowed
  // (<= 0: within), and that vertex; worst: the worst vertex error. Pricing for the search,
  // the region's own error against the bound; carrying, also its sum with the frame's, a_,
  // against allowed_.
  double excess_of(const RegionVertices& rv, std::size_t& vertex, double& worst) const;
  // Adds the error of region k at levels level[m] (masked FAP m, as load() lists them) to
  // the frame's, face_.
  void add_to_face(std::size_t k, const std::array<std::int64_t, kFapCount>& level);

  const CodingParams* params_;
  double bound_mm_;
  double lambda_q8_;
  std::vector<RegionVertices> region_;
  std::uint64_t regions_with_residual_ = 0;
  // The state of a packet's first frame, every region's previous mode none: what the search
  // prices residuals with.
  CodingState fresh_;

  // Per masked FAP of the region being carried (region order): its j, FAP index, the
  // prediction of the mode being priced, the target level, the input in steps, the step.
  std::size_t count_ = 0;
  std::array<std::size_t, kFapCount> j_{}, i_{};
  std::array<std::int64_t, kFapCount> base_{}, level_{}, target_{};
  std::array<double, kFapCount> y_{}, step_{};
  std::vector<double> d_;  // per vertex and axis: the region's error, mm [axis x V + v]
  // The frame's error so far at the region's vertices, as d_ (zero and unused when pricing
  // for the search: carrying_ false), and its largest length.
  std::vector<double> a_;
  double a_largest_ = 0;
  // Per vertex of the region, carrying: what the sum may reach, the bound, or more where the
  // frame's error so far and the region's own rounding already take the vertex beyond it.
  std::vector<double> allowed_;
  bool carrying_ = false;
  // The frame's error so far, per vertex of the face, mm [3 x vertex + axis]: the regions
  // carried and the plain FAPs (plain_, with their influences; not 48-50).
  std::vector<double> face_;
  std::vector<std::pair<std::size_t, std::vector<VisualInfluence>>> plain_;
  // The mode's result: its price and error, and its residuals.
  std::uint64_t cost_q8_ = 0;
  double error_mm_ = 0, excess_mm_ = 0;
  std::array<std::int64_t, kFapCount> residual_{};
};

}  // namespace fapx::codec

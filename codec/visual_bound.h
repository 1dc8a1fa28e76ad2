// The visual bound of patterns-only streams (docs/codec-measurements.md, "Encoder
// decisions"; spec/bitstream.md 11): once the search has chosen a region's pattern and
// rep_level, the region's error is looked at on the face (core/visual_model.h), and a region
// whose worst vertex moves more than the bound from where the input puts it gets the
// residual it needs, the cheapest in bits + lambda x distortion that brings it within the
// bound. The codec takes the face's displacements as plain data: it does not know the face.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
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
  // bound_mm: the largest vertex error of a region, in millimetres on the model's face.
  // lambda: bits per FAPU of absolute error (EncodeOptions::patterns_only_lambda).
  VisualBound(const CodingParams& params, const VisualModel& model, double bound_mm, double lambda);

  double bound_mm() const { return bound_mm_; }

  // The worst vertex error of region k, in mm, for the errors error_fapu[i] (decoded minus
  // input, FAPU) of the masked FAPs of the region: max over the face's vertices of the
  // length of sum_i error_i x displacement_i(vertex).
  double region_error_mm(std::size_t k, const std::bitset<kFapCount>& mask,
                         const std::array<double, kFapCount>& error_fapu) const;

  // Active region k of the frame being coded with the models and state of `state`, its
  // pattern and rep_level chosen in rs (mode none): keeps mode none when the region is
  // within the bound, else sets rs.mode and the residuals coded[i] of the region's masked
  // FAPs to the cheapest residual (bits + lambda x distortion) that brings it within the
  // bound (or, when even the quantised input is not, the one closest to it). Returns the
  // region's worst vertex error as it will decode.
  double carry(const CodingState& state, std::size_t k, const SearchInput& in, RegionSyntax& rs,
               std::array<std::int64_t, kFapCount>& coded);

  // For the packet search (codec/packet_search.h), which chooses pattern and rep_level
  // jointly with the residual the bound will need: what candidate (pattern, rep) of active
  // region k in a frame `in` adds to its price, in 1/256 bit. 0 when the region is within the
  // bound as pattern + rep; else the price of the spatial residual that brings it within (as
  // carry() prices it: the residual_coded bit after a region of mode none, the residual bits
  // and lambda x distortion, with the models every packet starts with), less the lambda x
  // distortion the search already counts, and never below 0 (so that the search's bounds on
  // prices stay bounds). Returns false when a prediction is out of range.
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
    std::vector<double> largest;  // per FAP j: the largest displacement of one FAPU, mm
  };
  // The residual of one mode (spatial or temporal) for the region being carried, greedy:
  // returns false when a prediction is out of range.
  bool residual_for(const CodingState& state, std::size_t k, const SearchInput& in,
                    const RegionSyntax& rs, bool temporal);
  // The masked FAPs of region k in `in` into count_, j_, i_, target_, y_, step_.
  void load(std::size_t k, const SearchInput& in);
  // The error of mode none with pattern and rep into d_; its worst vertex error, false when
  // a prediction is out of range.
  bool none_error(std::size_t k, int pattern, std::int64_t rep, double& error);
  // Worst vertex error of the region for the errors err_ (in mm), and the vertex.
  double worst_of(const RegionVertices& rv, std::size_t& vertex) const;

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
  // The mode's result: its price and error, and its residuals.
  std::uint64_t cost_q8_ = 0;
  double error_mm_ = 0;
  std::array<std::int64_t, kFapCount> residual_{};
};

}  // namespace fapx::codec

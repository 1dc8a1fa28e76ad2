// Tracks and codebooks made in code for the codec tests: a hand-built codebook whose
// patterns the generated tracks follow (plus noise), and the bound check of --quant.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "core/fap_table.h"
#include "core/frame.h"
#include "core/visual_model.h"
#include "patterns/codebook.h"

namespace fapx::testing {

inline Codebook hand_codebook() {
  Codebook codebook;
  codebook.description = "codec tests: hand-made";
  PatternRegion lips;
  lips.name = "lips";
  lips.faps = {4, 5, 8, 9, 51, 52};
  lips.representative = 0;
  lips.patterns = {
      MotionPattern{0, {1, -0.5, 0.8, 0.8, 1.2, -0.4}, -300, 300, 40},
      MotionPattern{0, {1, 1, 0.25, -0.25, 0.5, 1}, -300, 300, 25},
      MotionPattern{0, {1, 0, -1, -1, 2, 0}, -300, 300, 10},
  };
  lips.transitions = {{30, 5, 5}, {4, 20, 1}, {3, 1, 6}};
  PatternRegion brow;
  brow.name = "brow";
  brow.faps = {31, 32, 33, 34, 35, 36};
  brow.representative = 2;
  brow.patterns = {
      MotionPattern{2, {0.9, 0.9, 1, 1, 0.7, 0.7}, -200, 200, 30},
      MotionPattern{2, {-0.5, 0.5, 1, -1, 0.2, -0.2}, -200, 200, 30},
  };
  brow.transitions = {{25, 5}, {5, 25}};
  codebook.regions = {lips, brow};
  return codebook;
}

struct SynthOptions {
  int frames = 200;
  double fps = 25;
  std::uint32_t seed = 1;
  bool all_faps = false;  // every FAP 1..68 (else the codebook's FAPs, a few plain and 1, 2)
  double noise = 2.0;     // FAPU of noise off the patterns
  bool decimals = false;  // values with two decimals (else integers, as real files)
};

// Smooth motion along the hand codebook's patterns, switching pattern now and then.
inline Track synth_track(const SynthOptions& o) {
  const Codebook codebook = hand_codebook();
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise);
  std::uniform_int_distribution<int> coin(0, 99);
  Track track;
  track.name = "codec test " + std::to_string(o.seed);
  track.fps = o.fps;
  std::vector<int> pattern(codebook.regions.size(), 0);
  std::vector<double> walk(kFapCount, 0.0);
  Viseme viseme{1, 2, 30, 0};
  Expression expression{1, 40, 3, 10, 0, 1};
  auto finish = [&](double v) {
    return o.decimals ? std::round(v * 100.0) / 100.0 : std::round(v);
  };
  for (int f = 0; f < o.frames; ++f) {
    FapFrame frame;
    const double t = f / o.fps;
    for (std::size_t k = 0; k < codebook.regions.size(); ++k) {
      const PatternRegion& region = codebook.regions[k];
      if (coin(rng) < 4) pattern[k] = coin(rng) % static_cast<int>(region.patterns.size());
      const MotionPattern& p = region.patterns[static_cast<std::size_t>(pattern[k])];
      const double rep =
          150.0 * std::sin(2 * std::numbers::pi * (0.7 + 0.3 * static_cast<double>(k)) * t) +
          40.0 * std::sin(2 * std::numbers::pi * 2.3 * t);
      for (std::size_t j = 0; j < region.faps.size(); ++j)
        frame.set(region.faps[j], finish(p.alpha[j] * rep + noise(rng)));
    }
    std::vector<int> plain = {3, 19, 20, 23, 48, 49};
    if (o.all_faps) {
      plain.clear();
      for (int fap = 3; fap <= kFapCount; ++fap)
        if (!codebook.region_of_fap(fap)) plain.push_back(fap);
    }
    for (int fap : plain) {
      walk[static_cast<std::size_t>(fap - 1)] += noise(rng) * fap_info(fap).quant_step;
      frame.set(fap, finish(walk[static_cast<std::size_t>(fap - 1)]));
    }
    if (coin(rng) < 5) viseme.select1 = coin(rng) % 15;
    if (coin(rng) < 10) viseme.blend = coin(rng) % 64;
    if (coin(rng) < 3) expression.intensity1 = coin(rng) % 64;
    frame.mask.set(0);
    frame.mask.set(1);
    frame.viseme = viseme;
    frame.expression = expression;
    track.frames.push_back(frame);
  }
  return track;
}

// The bound --quant q (or --max-error e) promises for one FAP.
inline double error_bound(int fap, const EncodeOptions& options) {
  if (options.max_error) return *options.max_error;
  if (options.quant == 0) return 0.5;
  return fap_info(fap).quant_step * options.quant / 2.0;
}

// Masks, high-level FAPs and frame numbers equal; every low-level FAP within the bound
// (exact when quant 0 and the input is integral).
inline ::testing::AssertionResult within_bound(const Track& input, const Track& decoded,
                                               const EncodeOptions& options) {
  if (input.frames.size() != decoded.frames.size())
    return ::testing::AssertionFailure()
           << "frame count " << decoded.frames.size() << " != " << input.frames.size();
  for (std::size_t f = 0; f < input.frames.size(); ++f) {
    const FapFrame& a = input.frames[f];
    const FapFrame& b = decoded.frames[f];
    if (a.mask != b.mask) return ::testing::AssertionFailure() << "frame " << f << ": mask";
    if (a.has(1) && !(a.viseme == b.viseme))
      return ::testing::AssertionFailure() << "frame " << f << ": viseme";
    if (a.has(2) && !(a.expression == b.expression))
      return ::testing::AssertionFailure() << "frame " << f << ": expression";
    const long number =
        f < input.frame_numbers.size() ? input.frame_numbers[f] : static_cast<long>(f);
    if (decoded.frame_numbers.size() != decoded.frames.size() || decoded.frame_numbers[f] != number)
      return ::testing::AssertionFailure() << "frame " << f << ": frame number";
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
      if (!a.has(fap)) continue;
      const double err = std::fabs(a.get(fap) - b.get(fap));
      const bool integral = a.get(fap) == std::round(a.get(fap));
      const double bound =
          !options.max_error && options.quant == 0 && integral ? 0.0 : error_bound(fap, options);
      if (err > bound + 1e-9 * (1 + std::fabs(a.get(fap))))
        return ::testing::AssertionFailure()
               << "frame " << f << " FAP " << fap << ": |" << b.get(fap) << " - " << a.get(fap)
               << "| = " << err << " > bound " << bound;
    }
  }
  return ::testing::AssertionSuccess();
}

// A setting of the coder and a generated track to code with it.
struct CodingCase {
  EncodeOptions options;
  SynthOptions synth;
};

// The settings the decoder tests run through, on tracks of `frames` frames: Q = 0, 1, 4 and
// 16 (Q = 4 on the codebook's FAPs, the others on all 68; more noise at Q = 0, lossless),
// patterns-only on all FAPs, and max-error 3 on values with decimals. seed_base + Q seeds
// the Q tracks.
inline std::vector<CodingCase> coding_cases(int frames, std::uint32_t seed_base) {
  std::vector<CodingCase> cases;
  for (int quant : {0, 1, 4, 16}) {
    CodingCase c;
    c.options.quant = quant;
    c.synth.frames = frames;
    c.synth.all_faps = quant != 4;
    c.synth.seed = seed_base + static_cast<std::uint32_t>(quant);
    c.synth.noise = quant == 0 ? 4.0 : 2.0;
    cases.push_back(c);
  }
  CodingCase patterns_only;
  patterns_only.options.patterns_only = true;
  patterns_only.synth.frames = frames;
  patterns_only.synth.all_faps = true;
  cases.push_back(patterns_only);
  CodingCase max_error;
  max_error.options.max_error = 3.0;
  max_error.synth.frames = frames;
  max_error.synth.decimals = true;
  cases.push_back(max_error);
  return cases;
}

// A made-up face of 40 vertices: each low-level FAP moves 6 of them, by up to 0.05 mm per
// FAPU along each axis (a seeded draw).
inline std::shared_ptr<const VisualModel> synthetic_visual_model(std::uint32_t seed) {
  auto model = std::make_shared<VisualModel>();
  model->face = "synthetic";
  model->vertex_count = 40;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> vertex(0, model->vertex_count - 1);
  std::uniform_real_distribution<float> move(-0.05f, 0.05f);
  for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap)
    for (int n = 0; n < 6; ++n)
      model->influence[static_cast<std::size_t>(fap - 1)].push_back(
          VisualInfluence{vertex(rng), move(rng), move(rng), move(rng)});
  return model;
}

// Per frame, the largest over the codebook's regions of the worst vertex error (mm): the
// displacements of decoded - input summed vertex by vertex over the region's FAPs, straight
// from the influence lists.
inline std::vector<double> region_visual_errors(const Track& input, const Track& decoded,
                                                const Codebook& codebook,
                                                const VisualModel& model) {
  std::vector<double> worst(input.frames.size(), 0.0);
  for (std::size_t f = 0; f < input.frames.size(); ++f) {
    const FapFrame& a = input.frames[f];
    const FapFrame& b = decoded.frames[f];
    std::vector<bool> owned(kFapCount + 1, false);
    for (const PatternRegion& region : codebook.regions) {
      if (region.patterns.empty()) continue;
      std::vector<double> d(3 * model.vertex_count, 0.0);
      for (int fap : region.faps) {
        if (owned[static_cast<std::size_t>(fap)]) continue;  // a FAP is its first region's
        owned[static_cast<std::size_t>(fap)] = true;
        if (!a.has(fap)) continue;
        const double e = b.get(fap) - a.get(fap);
        for (const VisualInfluence& v : model.influence[static_cast<std::size_t>(fap - 1)]) {
          d[3 * v.vertex] += e * v.dx;
          d[3 * v.vertex + 1] += e * v.dy;
          d[3 * v.vertex + 2] += e * v.dz;
        }
      }
      for (std::uint32_t v = 0; v < model.vertex_count; ++v)
        worst[f] = std::max(worst[f], std::hypot(d[3 * v], d[3 * v + 1], d[3 * v + 2]));
    }
  }
  return worst;
}

}  // namespace fapx::testing

// The encoder's region search (codec/region_search.h): its pruned, reordered pricing must
// take exactly the decision of the exhaustive pricing of the same candidates, on the real
// tracks and on generated ones that reach its corners (FAPs coming and going, intra frames,
// all-zero residuals, predictions near the level limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "codec/codec.h"
#include "codec/encoder.h"
#include "codec/packet_search.h"
#include "codec/region_search.h"
#include "codec_test_support.h"
#include "common/test_data.h"
#include "core/error.h"
#include "core/fap_file.h"

namespace fapx {
namespace {

// The pruning floor is the least price of an integer: never above any value's price, and
// reached by some value.
TEST(RegionSearch, IntCostFloorIsTheLeastPriceOfAnyValue) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> p0(64, 65472);
  auto random_model = [&] {
    codec::IntModel model;
    model.nonzero.p0 = static_cast<std::uint16_t>(p0(rng));
    model.negative.p0 = static_cast<std::uint16_t>(p0(rng));
    for (auto& bit : model.more) bit.p0 = static_cast<std::uint16_t>(p0(rng));
    for (auto& bit : model.mantissa_top) bit.p0 = static_cast<std::uint16_t>(p0(rng));
    return model;
  };
  for (int trial = 0; trial < 60; ++trial) {
    codec::IntModel model = random_model();
    if (trial % 3 == 1) model.nonzero.p0 = 65000;  // zero almost certain
    if (trial % 3 == 2) model.nonzero.p0 = 200;    // zero almost never
    const std::uint32_t floor = codec::int_cost_floor_q8(model);
    std::uint32_t least = UINT32_MAX;
    for (std::int64_t v = -(1 << 16); v <= (1 << 16); ++v)
      least = std::min(least, codec::int_cost_q8(model, v));
    for (std::int64_t v : {std::int64_t{1} << 40, -(std::int64_t{1} << 45)})
      least = std::min(least, codec::int_cost_q8(model, v));
    EXPECT_EQ(floor, least) << "trial " << trial;
  }
}

// Encodes with every decision checked against the exhaustive pricing (throws on a
// difference); returns the stream.
std::vector<std::uint8_t> encode_checked(const Track& track, const Codebook& codebook,
                                         const EncodeOptions& options, bool check = true) {
  StreamEncoder encoder(TrackInfo{track.version, track.name, track.fps}, codebook, options);
  encoder.set_check_search(check);
  std::vector<std::uint8_t> out;
  for (std::size_t f = 0; f < track.frames.size(); ++f)
    encoder.push(track.frames[f], static_cast<long>(f), out);
  encoder.finish(out);
  return out;
}

std::vector<EncodeOptions> option_sets() {
  std::vector<EncodeOptions> sets;
  for (int q : {0, 1, 2, 4, 8, 16}) {
    EncodeOptions o;
    o.quant = q;
    sets.push_back(o);
  }
  EncodeOptions bounded;
  bounded.max_error = 3.0;
  sets.push_back(bounded);
  EncodeOptions compact;
  compact.patterns_only = true;
  compact.packet_search_beam = 0;  // frame by frame: the search the check applies to
  sets.push_back(compact);
  EncodeOptions whole_packets;  // the default patterns-only search (over each packet)
  whole_packets.patterns_only = true;
  sets.push_back(whole_packets);
  EncodeOptions short_packets;
  short_packets.quant = 2;
  short_packets.intra_period = 3;
  sets.push_back(short_packets);
  return sets;
}

TEST(RegionSearch, AgreesWithExhaustivePricingOnEveryRealTrack) {
  FAPX_REQUIRE_SHARED_DATA(data);
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "fap"))
    if (entry.is_regular_file() && entry.path().extension() == ".fap")
      files.push_back(entry.path());
  ASSERT_GT(files.size(), 10u);
  for (const auto& file : files) {
    const Track track = read_fap_file(file).track;
    for (const EncodeOptions& options : option_sets()) {
      std::vector<std::uint8_t> checked;
      ASSERT_NO_THROW(checked = encode_checked(track, default_codebook(), options)) << file;
      // The check changes nothing: the same bytes without it.
      EXPECT_EQ(checked, encode_checked(track, default_codebook(), options, false)) << file;
    }
  }
}

// FAPs that come and go (a FAP without a previous level is predicted spatially even in a
// temporal residual), on the generated all-FAP track.
Track with_gaps(Track track, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> coin(0, 99);
  for (FapFrame& frame : track.frames)
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap)
      if (coin(rng) < 15) frame.mask.reset(static_cast<std::size_t>(fap - 1));
  return track;
}

TEST(RegionSearch, AgreesWithExhaustivePricingWhenFapsComeAndGo) {
  testing::SynthOptions so;
  so.frames = 150;
  so.all_faps = true;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    so.seed = seed;
    const Track track = with_gaps(testing::synth_track(so), seed);
    for (const EncodeOptions& options : option_sets()) {
      ASSERT_NO_THROW(encode_checked(track, testing::hand_codebook(), options))
          << "seed " << seed << " quant " << options.quant;
      ASSERT_NO_THROW(encode_checked(track, default_codebook(), options))
          << "seed " << seed << " quant " << options.quant;
    }
  }
}

// Still and exactly-on-pattern frames: all-zero residuals, sent as mode "none", are the
// case the search hands to its in-order pricing.
TEST(RegionSearch, AgreesWithExhaustivePricingOnExactPatterns) {
  testing::SynthOptions so;
  so.frames = 120;
  so.noise = 0.0;
  const Track moving = testing::synth_track(so);
  Track still = moving;
  for (std::size_t f = 10; f < still.frames.size(); ++f) still.frames[f] = still.frames[10];
  for (const Track* track : {&moving, static_cast<const Track*>(&still)}) {
    for (const EncodeOptions& options : option_sets())
      ASSERT_NO_THROW(encode_checked(*track, testing::hand_codebook(), options));
  }
}

// A steep pattern (FAP 19 at 1000 x FAP 23, whose step is 128 times larger) and large
// values: rep levels whose predictions or motion leave the level range take the per-FAP
// range checks, and are passed over.
TEST(RegionSearch, AgreesWithExhaustivePricingNearTheLevelLimit) {
  Codebook steep;
  PatternRegion region;
  region.name = "steep";
  region.faps = {23, 19};
  region.representative = 0;
  region.patterns = {MotionPattern{0, {1, 1000}, -1e10, 1e10, 10},
                     MotionPattern{0, {1, -1000}, -1e10, 1e10, 10}};
  region.transitions = {{5, 5}, {5, 5}};
  steep.regions = {region};
  Track track;
  track.name = "steep";
  const std::array<double, 6> rep_values = {1e10, -1e10, 1e10, 300, 1e9, -1e10};
  for (std::size_t f = 0; f < 30; ++f) {
    FapFrame frame;
    frame.set(23, rep_values[f % rep_values.size()]);
    frame.set(19, static_cast<double>(f % 4));
    track.frames.push_back(frame);
  }
  EncodeOptions options;
  options.quant = 1;
  options.embed_codebook = true;
  std::vector<std::uint8_t> bytes;
  ASSERT_NO_THROW(bytes = encode_checked(track, steep, options));
  const DecodedStream decoded = decode_stream(bytes, "steep");
  EXPECT_TRUE(decoded.warnings.empty());
  EXPECT_TRUE(testing::within_bound(track, decoded.track, options));
}

// The packet search minimises bits + lambda x |error| over a whole packet, with prices
// that ignore the models' adaptation: on generated tracks and on the real 25 fps ones
// its total (stream bits plus lambda x the summed |error| of the region FAPs) must come
// out below the frame-by-frame search's, and every FAP must still be carried.
double patterns_only_total(const Track& track, const Codebook& codebook, int beam,
                           std::size_t& bytes) {
  EncodeOptions options;
  options.patterns_only = true;
  options.packet_search_beam = beam;
  const auto stream = encode_track(track, codebook, options);
  bytes = stream.size();
  const DecodedStream decoded = decode_stream(stream, "packet search", &codebook);
  EXPECT_EQ(decoded.track.frames.size(), track.frames.size());
  double error = 0;
  for (std::size_t f = 0; f < track.frames.size() && f < decoded.track.frames.size(); ++f) {
    EXPECT_EQ(decoded.track.frames[f].mask, track.frames[f].mask) << "frame " << f;
    for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap)
      if (track.frames[f].has(fap) && codebook.region_of_fap(fap))
        error += std::fabs(track.frames[f].get(fap) - decoded.track.frames[f].get(fap));
  }
  return 8.0 * static_cast<double>(bytes) + options.patterns_only_lambda * error;
}

TEST(PacketSearch, CostsLessThanFrameByFrameOnGeneratedTracks) {
  const Codebook codebook = testing::hand_codebook();
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    testing::SynthOptions so;
    so.seed = seed;
    so.noise = 6;
    const Track track = testing::synth_track(so);
    std::size_t bytes_packet = 0, bytes_frame = 0;
    const double packet =
        patterns_only_total(track, codebook, kDefaultPacketSearchBeam, bytes_packet);
    const double frame = patterns_only_total(track, codebook, 0, bytes_frame);
    EXPECT_LT(packet, frame) << "seed " << seed;
    // One path is the frame-by-frame search with its own candidates: it codes too.
    std::size_t bytes_one = 0;
    EXPECT_GT(patterns_only_total(track, codebook, 1, bytes_one), 0.0);
  }
}

TEST(PacketSearch, CostsLessThanFrameByFrameOnTheRealTracks) {
  FAPX_REQUIRE_SHARED_DATA(data);
  double packet = 0, frame = 0;
  std::size_t tracks = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data / "fap" / "xface")) {
    if (entry.path().extension() != ".fap") continue;
    const Track track = read_fap_file(entry.path()).track;
    std::size_t bytes_packet = 0, bytes_frame = 0;
    const double one_packet =
        patterns_only_total(track, default_codebook(), kDefaultPacketSearchBeam, bytes_packet);
    const double one_frame = patterns_only_total(track, default_codebook(), 0, bytes_frame);
    EXPECT_LT(one_packet, one_frame) << entry.path();
    packet += one_packet;
    frame += one_frame;
    ++tracks;
  }
  ASSERT_GT(tracks, 0u);
  EXPECT_LT(packet, frame);
}

// The packet search, written plainly: every candidate of every path priced in full, in
// loop order, kept by sorted insertion. PacketSearch prunes by bounds, caches distortions
// and prices the candidates in another order; it must choose exactly what this chooses.
struct ReferencePath {
  double cost = 0;
  int pattern = -1;
  std::int64_t rep = 0, last_change = 0, predicted = 0;
  bool have_change = false;
  std::uint64_t err_hold = 0, err_velocity = 0;
  std::size_t parent = 0;
};

std::int64_t reference_rep_candidate(double value) {
  const double limit = static_cast<double>(wire::kMaxInputLevel);
  const double x = std::clamp(value, -limit, limit);
  return static_cast<std::int64_t>(x + std::copysign(0.5, x));
}

void reference_track_error(std::uint64_t& sum, std::int64_t error) {
  const std::uint64_t magnitude = static_cast<std::uint64_t>(error < 0 ? -error : error);
  sum = sum - (sum >> 2) + std::min<std::uint64_t>(magnitude, 1u << 20);
}

struct PacketFrame {
  std::bitset<kFapCount> mask;
  std::array<double, kFapCount> scaled{};
  std::array<std::int64_t, kFapCount> target{};
};

// The (pattern, rep, predicted rep) of region k in every frame of the packet (pattern -1:
// region inactive).
std::vector<std::array<std::int64_t, 3>> reference_region(const codec::CodingParams& params,
                                                          std::size_t k, double lambda,
                                                          std::size_t beam,
                                                          const std::vector<PacketFrame>& frames) {
  const codec::RegionTable& region = params.regions[k];
  const codec::RegionModels& models = params.initial.region[k];
  const std::size_t patterns = region.patterns.size();
  const double lambda_q8 = lambda * 256.0;
  std::vector<std::vector<ReferencePath>> layers;
  std::vector<std::size_t> active;
  for (std::size_t t = 0; t < frames.size(); ++t) {
    const PacketFrame& f = frames[t];
    if (!codec::region_active(region, f.mask)) continue;
    const std::vector<ReferencePath> from =
        layers.empty() ? std::vector<ReferencePath>(1) : layers.back();
    const bool intra = t == 0;
    std::vector<std::size_t> js;
    for (std::size_t j = 0; j < region.faps.size(); ++j)
      if (f.mask.test(codec::fap_index(region.faps[j]))) js.push_back(j);
    std::vector<double> num(patterns), den(patterns), error(patterns);
    double sum_y2 = 0;
    for (std::size_t j : js) sum_y2 += std::pow(f.scaled[codec::fap_index(region.faps[j])], 2);
    std::array<int, 3> top{-1, -1, -1};
    for (std::size_t p = 0; p < patterns; ++p) {
      for (std::size_t j : js) {
        const double r = region.patterns[p].ratio[j];
        num[p] += r * f.scaled[codec::fap_index(region.faps[j])];
        den[p] += r * r;
      }
      error[p] = den[p] > 0 ? sum_y2 - num[p] * num[p] / den[p] : sum_y2;
      int candidate = static_cast<int>(p);
      for (int& slot : top) {
        if (slot < 0 ||
            error[static_cast<std::size_t>(candidate)] < error[static_cast<std::size_t>(slot)])
          std::swap(slot, candidate);
        if (candidate < 0) break;
      }
    }
    std::vector<ReferencePath> kept;
    auto offer = [&](const ReferencePath& next) {
      if (kept.size() == beam && !(next.cost < kept.back().cost)) return;
      for (std::size_t q = 0; q < kept.size(); ++q) {
        const ReferencePath& o = kept[q];
        if (o.rep != next.rep || o.pattern != next.pattern || o.last_change != next.last_change ||
            o.have_change != next.have_change)
          continue;
        if (!(next.cost < o.cost)) return;
        kept.erase(kept.begin() + static_cast<long>(q));
        break;
      }
      auto at = std::upper_bound(kept.begin(), kept.end(), next.cost,
                                 [](double c, const ReferencePath& q) { return c < q.cost; });
      kept.insert(at, next);
      if (kept.size() > beam) kept.pop_back();
    };
    auto extend = [&](std::size_t h, int pattern, std::int64_t rep, double cost) {
      const ReferencePath& path = from[h];
      ReferencePath next = path;
      next.cost = cost;
      next.pattern = pattern;
      next.rep = rep;
      const std::int64_t velocity =
          path.have_change && path.err_velocity < path.err_hold ? path.last_change : 0;
      next.predicted = path.rep + velocity;
      next.parent = h;
      if (!intra && path.pattern >= 0) {
        const std::int64_t change = rep - path.rep;
        reference_track_error(next.err_hold, change);
        if (path.have_change) reference_track_error(next.err_velocity, change - path.last_change);
        next.last_change = change;
        next.have_change = true;
      }
      return next;
    };
    for (std::size_t h = 0; h < from.size(); ++h) {
      const ReferencePath& path = from[h];
      const std::int64_t predicted = extend(h, 0, 0, 0).predicted;
      std::vector<int> tried(top.begin(), top.end());
      if (path.pattern >= 0 && std::find(top.begin(), top.end(), path.pattern) == top.end())
        tried.push_back(path.pattern);
      for (int p : tried) {
        if (p < 0) continue;
        const auto pu = static_cast<std::size_t>(p);
        const double projected = den[pu] > 0 ? num[pu] / den[pu] : static_cast<double>(path.rep);
        std::vector<std::int64_t> reps{reference_rep_candidate(projected)};
        if (!intra) reps.insert(reps.end(), {predicted, path.rep});
        const std::size_t rep_i = codec::fap_index(region.patterns[pu].rep_fap);
        if (f.mask.test(rep_i)) reps.push_back(f.target[rep_i]);
        if (!intra)
          reps.push_back(
              reference_rep_candidate(0.5 * (static_cast<double>(predicted) + projected)));
        for (std::size_t r = 0; r < reps.size(); ++r) {
          const std::int64_t rep = reps[r];
          if (std::find(reps.begin(), reps.begin() + static_cast<long>(r), rep) !=
              reps.begin() + static_cast<long>(r))
            continue;
          const std::uint32_t pattern_cost =
              codec::pattern_index_cost_q8(models, region, path.pattern + 1, p);
          const std::uint32_t rep_cost =
              intra ? codec::int_cost_q8(models.rep_intra[pu], rep)
                    : codec::int_cost_q8(models.rep_delta, rep - predicted);
          double d = 0;
          bool valid = true;
          for (std::size_t j : js) {
            const std::size_t i = codec::fap_index(region.faps[j]);
            std::int64_t level = 0;
            valid = valid && codec::round_level(
                                 region.patterns[pu].ratio[j] * static_cast<double>(rep), level);
            d += std::fabs(f.scaled[i] - static_cast<double>(level)) * params.step[i];
          }
          if (valid) offer(extend(h, p, rep, path.cost + pattern_cost + rep_cost + d * lambda_q8));
        }
      }
    }
    if (kept.empty())
      for (std::size_t h = 0; h < from.size(); ++h) offer(extend(h, 0, 0, from[h].cost));
    layers.push_back(kept);
    active.push_back(t);
  }
  std::vector<std::array<std::int64_t, 3>> out(frames.size(), {-1, 0, 0});
  std::size_t index = 0;
  for (std::size_t layer = layers.size(); layer-- > 0;) {
    const ReferencePath& path = layers[layer][index];
    out[active[layer]] = {path.pattern, path.rep, path.predicted};
    index = path.parent;
  }
  return out;
}

// Every packet of the track through both, packets of `period` frames.
void expect_same_as_reference(const Track& track, const Codebook& codebook, std::size_t period,
                              std::size_t beam, const std::string& what) {
  const codec::CodingParams params = codec::make_coding_params(
      codebook, wire::kQuantModeFapQuant, 1, 0, true, track.frames.front().mask, "test");
  codec::PacketSearch search(params, kDefaultPatternsOnlyLambda, beam);
  std::size_t compared = 0;
  for (std::size_t first = 0; first < track.frames.size(); first += period) {
    std::vector<PacketFrame> frames;
    search.clear();
    for (std::size_t t = first; t < std::min(track.frames.size(), first + period); ++t) {
      PacketFrame f;
      f.mask = track.frames[t].mask;
      for (int fap = kFirstLowLevelFap; fap <= kFapCount; ++fap) {
        const std::size_t i = codec::fap_index(fap);
        if (!f.mask.test(i)) continue;
        f.scaled[i] = track.frames[t].value[i] / params.step[i];
        f.target[i] = std::llround(f.scaled[i]);
      }
      search.add_frame(f.mask, f.scaled, f.target);
      frames.push_back(f);
    }
    search.solve();
    for (std::size_t k = 0; k < params.regions.size(); ++k) {
      if (params.regions[k].patterns.empty()) continue;
      const auto expected = reference_region(params, k, kDefaultPatternsOnlyLambda, beam, frames);
      for (std::size_t t = 0; t < frames.size(); ++t) {
        if (expected[t][0] < 0) continue;
        const codec::RegionSyntax& got = search.decision(t, k);
        ASSERT_EQ(got.pattern, expected[t][0]) << what << " frame " << first + t << " region " << k;
        ASSERT_EQ(got.rep, expected[t][1]) << what << " frame " << first + t << " region " << k;
        if (t > 0) {
          ASSERT_EQ(search.predicted_rep(t, k), expected[t][2]) << what << " frame " << first + t;
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 0u) << what;
}

TEST(PacketSearch, ChoosesAsThePlainSearchOnGeneratedTracks) {
  const Codebook codebook = testing::hand_codebook();
  for (std::uint32_t seed : {1u, 2u, 3u, 4u}) {
    testing::SynthOptions so;
    so.seed = seed;
    so.noise = seed * 3.0;
    const Track track = testing::synth_track(so);
    for (std::size_t beam : {std::size_t{1}, std::size_t{3}, std::size_t{8}})
      expect_same_as_reference(track, codebook, 25, beam,
                               "seed " + std::to_string(seed) + " beam " + std::to_string(beam));
  }
}

TEST(PacketSearch, ChoosesAsThePlainSearchOnTheRealTracks) {
  FAPX_REQUIRE_SHARED_DATA(data);
  std::size_t tracks = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data / "fap" / "xface")) {
    if (entry.path().extension() != ".fap") continue;
    const Track track = read_fap_file(entry.path()).track;
    expect_same_as_reference(track, default_codebook(), 25, kDefaultPacketSearchBeam,
                             entry.path().filename().string());
    ++tracks;
  }
  EXPECT_GT(tracks, 0u);
}

// The packet search codes a packet when its last frame is in: a value that cannot be coded
// is reported then (or by finish()), still naming its frame and FAP.
TEST(PacketSearch, ReportsAValueThatCannotBeCodedWithItsFrame) {
  const Codebook codebook = testing::hand_codebook();
  const Track track = testing::synth_track(testing::SynthOptions{});
  EncodeOptions options;
  options.patterns_only = true;
  options.intra_period = 10;
  StreamEncoder encoder(TrackInfo{}, codebook, options);
  std::vector<std::uint8_t> out;
  for (long f = 0; f < 13; ++f) {
    FapFrame frame = track.frames[static_cast<std::size_t>(f)];
    if (f == 12) frame.set(3, std::nan(""));
    encoder.push(frame, f, out);
  }
  const std::size_t after_first_packet = out.size();
  EXPECT_GT(after_first_packet, 0u);
  try {
    encoder.finish(out);
    ADD_FAILURE() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 12: FAP 3"), std::string::npos) << e.what();
  }
  EXPECT_EQ(out.size(), after_first_packet);  // nothing of the bad packet went out
}

}  // namespace
}  // namespace fapx

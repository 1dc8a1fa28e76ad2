// The range coder and the integer binarisation: encoder and decoder agree on every symbol
// and on tell() after every symbol; the output is close to the entropy of the source.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "codec/frame_syntax.h"
#include "codec/int_coder.h"
#include "codec/range_coder.h"

namespace fapx::codec {
namespace {

TEST(RangeCoder, SeededBitsRoundTripWithAgreeingTell) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    // Four sources of different skew, each with its own adaptive model.
    const std::array<double, 4> p_one = {0.5, 0.1, 0.02, 0.7};
    std::vector<int> bits(20000);
    std::vector<int> source(bits.size());
    double entropy = 0;
    for (std::size_t i = 0; i < bits.size(); ++i) {
      source[i] = static_cast<int>(rng() % 4);
      const double p = p_one[static_cast<std::size_t>(source[i])];
      bits[i] = uniform(rng) < p;
      entropy += -std::log2(bits[i] ? p : 1 - p);
    }
    std::vector<std::uint8_t> out;
    RangeEncoder enc(out);
    std::array<BitModel, 4> enc_models{};
    std::vector<std::uint64_t> tells;
    for (std::size_t i = 0; i < bits.size(); ++i) {
      if (i % 7 == 3) {
        enc.encode_bypass(bits[i]);
      } else {
        enc.encode(enc_models[static_cast<std::size_t>(source[i])], bits[i]);
      }
      tells.push_back(enc.tell_q8());
    }
    enc.finish();

    RangeDecoder dec(out.data(), out.data() + out.size());
    std::array<BitModel, 4> dec_models{};
    for (std::size_t i = 0; i < bits.size(); ++i) {
      const int bit = i % 7 == 3 ? dec.decode_bypass()
                                 : dec.decode(dec_models[static_cast<std::size_t>(source[i])]);
      ASSERT_EQ(bit, bits[i]) << "seed " << seed << " symbol " << i;
      ASSERT_EQ(dec.tell_q8(), tells[i]) << "seed " << seed << " symbol " << i;
    }
    EXPECT_FALSE(dec.corrupt());
    // The bypass symbols cost one bit each: add what the ideal coder would pay for them
    // (entropy above counted them at their model's skew, so compare against a bound).
    const double bytes_bound = (entropy + bits.size() / 7.0) / 8.0 * 1.05 + 8;
    EXPECT_LT(out.size(), bytes_bound) << "seed " << seed;
    // tell() at the end is within a byte or two of the real size.
    EXPECT_NEAR(tells.back() / 256.0 / 8.0, static_cast<double>(out.size()), 2.0);
  }
}

TEST(RangeCoder, CompressesSkewedSourceNearEntropy) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::uint8_t> out;
  RangeEncoder enc(out);
  BitModel model;
  const int n = 50000;
  const double p = 0.05;
  for (int i = 0; i < n; ++i) enc.encode(model, uniform(rng) < p);
  enc.finish();
  const double entropy_bytes = n * (-(p * std::log2(p) + (1 - p) * std::log2(1 - p))) / 8;
  // The model settles at an adaptation rate of 1/16 (fast enough for one-second packets);
  // on a stationary source that costs some percent over the entropy, never much more.
  EXPECT_LT(out.size(), entropy_bytes * 1.16);
  EXPECT_GT(out.size(), entropy_bytes * 0.90);
}

TEST(RangeCoder, EmptyPayloadAndFlushTrimming) {
  std::vector<std::uint8_t> out;
  RangeEncoder enc(out);
  enc.finish();
  EXPECT_TRUE(out.empty());  // nothing coded: every byte is an implied zero
  std::vector<std::uint8_t> out2;
  RangeEncoder enc2(out2);
  BitModel m;
  enc2.encode(m, 1);
  enc2.finish();
  RangeDecoder dec(out2.data(), out2.data() + out2.size());
  BitModel m2;
  EXPECT_EQ(dec.decode(m2), 1);
  EXPECT_LE(out2.size(), 2u);
}

TEST(IntCoder, RoundTripsEdgeValuesAndCostMatchesTell) {
  const std::int64_t big = (std::int64_t{1} << (wire::kMaxIntClass + 1)) - 1;
  std::vector<std::int64_t> values = {0,      1,       -1,  2,    -2,           3, 7, -8, 255, 256,
                                      -65536, 1 << 20, big, -big, 12345678901LL};
  std::mt19937 rng(4);
  std::geometric_distribution<int> geo(0.3);
  for (int i = 0; i < 3000; ++i) values.push_back((rng() & 1 ? 1 : -1) * geo(rng));
  std::vector<std::uint8_t> out;
  RangeEncoder enc(out);
  IntModel model;
  std::uint64_t estimated = 0;
  for (std::int64_t v : values) {
    estimated += int_cost_q8(model, v);
    encode_int(enc, model, v);
  }
  const std::uint64_t told = enc.tell_q8();
  enc.finish();
  RangeDecoder dec(out.data(), out.data() + out.size());
  IntModel dmodel;
  for (std::size_t i = 0; i < values.size(); ++i)
    ASSERT_EQ(decode_int(dec, dmodel), values[i]) << i;
  EXPECT_EQ(dec.tell_q8(), told);
  // The encoder's estimates (from the same models) sum to what tell() measured, within 1%.
  EXPECT_NEAR(static_cast<double>(estimated), static_cast<double>(told), 0.01 * told + 256 * 8);
}

// The update written as selects against the spec's rule (5.1), written as branches.
TEST(BitModel, UpdateFollowsTheSpecRule) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20000; ++trial) {
    BitModel model;
    model.p0 = static_cast<std::uint16_t>(3 + rng() % (kProbOne - 5));
    model.count = static_cast<std::uint16_t>(rng() % (kMaturedCount + 1));
    const int bit = static_cast<int>(rng() & 1);
    const int shift = kAdaptShift[model.count];
    const std::uint32_t expected =
        bit ? model.p0 - (model.p0 >> shift) : model.p0 + ((kProbOne - model.p0) >> shift);
    const int expected_count = model.count < kMaturedCount ? model.count + 1 : model.count;
    model.update(bit);
    ASSERT_EQ(model.p0, expected) << "trial " << trial;
    ASSERT_EQ(model.count, expected_count) << "trial " << trial;
  }
  // Repeated ones and zeros stop at the ends of [3, 65533].
  BitModel ones;
  BitModel zeros;
  for (int i = 0; i < 2000; ++i) {
    ones.update(1);
    zeros.update(0);
  }
  EXPECT_GE(ones.p0, 3u);
  EXPECT_LE(zeros.p0, kProbOne - 3);
}

// decode_data() (the bin written with masks) and update_masked() give decode()'s and
// update()'s values: bits, models and coder state, over models of every probability and
// age, the extremes p0 = 1 and 65535 included (and 0 over noise), with bypass bins between.
TEST(RangeCoder, DataBinsDecodeAsTheBranchingOnes) {
  std::mt19937 rng(17);
  std::vector<BitModel> models(64);
  for (std::size_t i = 0; i < models.size(); ++i) {
    const std::uint32_t edge[] = {1, 2, kProbOne - 1, kProbOne / 2};
    models[i].p0 = static_cast<std::uint16_t>(i < 4 ? edge[i] : rng() % kProbOne);
    models[i].count = static_cast<std::uint16_t>(rng() % (kMaturedCount + 1));
  }
  std::vector<std::uint8_t> out;
  RangeEncoder enc(out);
  std::vector<BitModel> enc_models = models;
  std::vector<std::size_t> which(30000);
  for (std::size_t n = 0; n < which.size(); ++n) {
    which[n] = rng() % (models.size() + 1);  // models.size(): a bypass bin
    const int bit = static_cast<int>(rng() % 3 == 0);
    if (which[n] == models.size()) {
      enc.encode_bypass(bit);
    } else {
      enc.encode(enc_models[which[n]], bit);
    }
  }
  enc.finish();
  // Decoded twice more over noise: the two forms must agree on any bytes, not only on ours.
  std::vector<std::uint8_t> noise(out.size());
  for (auto& byte : noise) byte = static_cast<std::uint8_t>(rng());
  for (const std::vector<std::uint8_t>* bytes : {&out, &noise}) {
    RangeDecoder branching(bytes->data(), bytes->data() + bytes->size());
    RangeDecoder masked = branching;
    std::vector<BitModel> a = models;
    // p0 = 0 cannot be encoded (a 0 would leave no range) but can be met when decoding.
    if (bytes == &noise) a[0].p0 = 0;
    std::vector<BitModel> b = a;
    for (std::size_t n = 0; n < which.size(); ++n) {
      if (which[n] == models.size()) {
        ASSERT_EQ(branching.decode_bypass(), masked.decode_bypass()) << n;
      } else {
        ASSERT_EQ(branching.decode(a[which[n]]), masked.decode_data(b[which[n]])) << n;
        ASSERT_EQ(a[which[n]].p0, b[which[n]].p0) << n;
        ASSERT_EQ(a[which[n]].count, b[which[n]].count) << n;
      }
      ASSERT_TRUE(branching == masked) << n;
    }
  }
}

TEST(BitModel, PriorsFromCounts) {
  const BitModel strong = model_from_counts(990, 10);
  EXPECT_GT(strong.p0, 0.97 * kProbOne);
  EXPECT_EQ(strong.count, kMaturedCount);
  const BitModel none = model_from_counts(0, 0);
  EXPECT_EQ(none.p0, kProbOne / 2);
  EXPECT_EQ(none.count, 0);
}

}  // namespace
}  // namespace fapx::codec

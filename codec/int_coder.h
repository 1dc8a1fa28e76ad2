// Signed integers over the range coder (spec/bitstream.md, 5.3, "int(m)"): one 16-ary
// token per integer (0, +1, -1, ..., +7, -7, escape), so that a FAP costs one symbol;
// an escaped magnitude continues in an adaptive Exp-Golomb binarisation (sign, unary
// class with one context per class, the top mantissa bit adaptive, the rest bypass).
#pragma once

#include <array>
#include <bit>
#include <cstdint>

#include "codec/range_coder.h"
#include "codec/wire.h"

namespace fapx::codec {

inline constexpr int kTokenEscape = 15;
inline constexpr std::int64_t kTokenMaxMagnitude = 7;  // |value| <= 7 has a token of its own
inline constexpr int kClassContexts = 12;

// The token of value (|value| <= 7): 0, then +m at 2m - 1 and -m at 2m.
inline int token_of(std::int64_t value) {
  return value > 0 ? static_cast<int>(2 * value - 1) : static_cast<int>(-2 * value);
}
inline constexpr std::array<std::int8_t, kCdfSymbols> kTokenValue = {0,  1, -1, 2, -2, 3, -3, 4,
                                                                     -4, 5, -5, 6, -6, 7, -7, 0};

// The initial token probabilities: those that version 1's binarisation gave a fresh model
// (every bin at 1/2): 0 at 1/2, +-1 at 1/8 each, +-2 and +-3 at 1/32, +-4..+-7 at 1/128,
// and 1/16 for all larger magnitudes.
inline constexpr CdfModel kTokenPrior =
    cdf_from_weights({64, 16, 16, 4, 4, 4, 4, 1, 1, 1, 1, 1, 1, 1, 1, 8});

struct IntModel {
  CdfModel token = kTokenPrior;
  BitModel negative;                                  // sign of an escaped value
  std::array<BitModel, kClassContexts> more;          // class > k
  std::array<BitModel, kClassContexts> mantissa_top;  // first bit below the leading one
};

inline std::uint64_t magnitude_of(std::int64_t value) {
  return value < 0 ? 0 - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value);
}
inline int magnitude_class(std::uint64_t magnitude) {  // magnitude >= 1
  return 63 - std::countl_zero(magnitude);
}
inline std::size_t class_context(int k) {
  return static_cast<std::size_t>(k < kClassContexts ? k : kClassContexts - 1);
}

// An escaped value: rest = |value| - 7 >= 1, Exp-Golomb class by class.
inline void encode_escape(RangeEncoder& rc, IntModel& model, std::int64_t value) {
  rc.encode(model.negative, value < 0);
  const std::uint64_t rest = magnitude_of(value) - kTokenMaxMagnitude;
  const int k = magnitude_class(rest);
  for (int j = 0; j < k; ++j) rc.encode(model.more[class_context(j)], 1);
  if (k < wire::kMaxIntClass) rc.encode(model.more[class_context(k)], 0);
  if (k == 0) return;
  rc.encode(model.mantissa_top[class_context(k)], static_cast<int>((rest >> (k - 1)) & 1));
  for (int j = k - 2; j >= 0; --j) rc.encode_bypass(static_cast<int>((rest >> j) & 1));
}

// Precondition: |value| < 2^(kMaxIntClass + 1).
inline void encode_int(RangeEncoder& rc, IntModel& model, std::int64_t value) {
  if (magnitude_of(value) <= kTokenMaxMagnitude) {
    rc.encode(model.token, token_of(value));
    return;
  }
  rc.encode(model.token, kTokenEscape);
  encode_escape(rc, model, value);
}

inline std::int64_t decode_escape(RangeDecoder& rc, IntModel& model) {
  const int negative = rc.decode(model.negative);
  int k = 0;
  while (k < wire::kMaxIntClass && rc.decode(model.more[class_context(k)])) ++k;
  std::uint64_t rest = 1;
  if (k > 0) {
    rest =
        (rest << 1) | static_cast<std::uint64_t>(rc.decode(model.mantissa_top[class_context(k)]));
    for (int j = k - 2; j >= 0; --j)
      rest = (rest << 1) | static_cast<std::uint64_t>(rc.decode_bypass());
  }
  const auto v = static_cast<std::int64_t>(rest) + kTokenMaxMagnitude;
  return negative ? -v : v;
}

inline std::int64_t decode_int(RangeDecoder& rc, IntModel& model) {
  const int token = rc.decode(model.token);
  if (token != kTokenEscape) [[likely]]
    return kTokenValue[static_cast<std::size_t>(token)];
  return decode_escape(rc, model);
}

// What encode_int would cost now, in 1/256 bit (the models are not changed).
inline std::uint32_t int_cost_q8(const IntModel& model, std::int64_t value) {
  const std::uint64_t magnitude = magnitude_of(value);
  if (magnitude <= kTokenMaxMagnitude) return symbol_cost_q8(model.token, token_of(value));
  std::uint32_t cost =
      symbol_cost_q8(model.token, kTokenEscape) + bit_cost_q8(model.negative, value < 0);
  const std::uint64_t rest = magnitude - kTokenMaxMagnitude;
  const int k = magnitude_class(rest);
  for (int j = 0; j < k; ++j) cost += bit_cost_q8(model.more[class_context(j)], 1);
  if (k < wire::kMaxIntClass) cost += bit_cost_q8(model.more[class_context(k)], 0);
  if (k == 0) return cost;
  cost +=
      bit_cost_q8(model.mantissa_top[class_context(k)], static_cast<int>((rest >> (k - 1)) & 1));
  return cost + static_cast<std::uint32_t>(k - 1) * kBypassCostQ8;
}

// A lower bound of int_cost_q8(model, v) over every v: the cost of the likeliest token.
inline std::uint32_t int_min_cost_q8(const IntModel& model) {
  std::uint32_t best = 0;
  for (int s = 0; s < kCdfSymbols; ++s) best = std::max(best, model.token.freq(s));
  return kCdfBits * 256 - log2_any_q8(best);
}

}  // namespace fapx::codec

// Signed integers over the rANS coder (spec/entropy-coding.md 4, "int(v)"): one adaptive
// 16-ary token for the magnitude (0, 1, then two tokens per Exp-Golomb class: the class and
// its top mantissa bit, 2, 3, 4..5, 6..7, 8..11, ..., 128..191; token 15 escapes), an
// adaptive sign bit when the magnitude is not 0, then the rest of the mantissa as raw bits
// whose count the token gives. Escaped magnitudes (>= 192) code their Exp-Golomb class
// with a second adaptive 16-ary model, then raw bits. The decoder has no branch on the value
// but the (rare) escape.
#pragma once

#include <array>
#include <bit>
#include <cstdint>

#include "codec/range_coder.h"
#include "codec/wire.h"

namespace fapx::codec {

struct IntModel {
  BitModel nonzero;
  SymbolModel token;  // the magnitude, given it is not 0
  BitModel negative;
  SymbolModel escape_class;  // bit_width(|v| - 255) - 1, 15 meaning 15 or more
};

inline constexpr int kEscapeToken = kSymbolCount - 1;
inline constexpr std::uint64_t kEscapeBase = 255;  // escaped: |v| - 255 >= 1
inline constexpr int kEscapeClassExtraBits = 5;    // class - 15 after class token 15

struct TokenShape {
  std::uint32_t base;  // least magnitude of the token
  int raw;             // raw bits after it (magnitude - base)
};
// Token 0: 1; then two per Exp-Golomb class k >= 1 (top mantissa bit 0, 1): 2, 3, 4..5,
// 6..7, 8..11, ..., 192..255; token 15 escapes.
inline constexpr std::array<TokenShape, kSymbolCount> kTokenShape = [] {
  std::array<TokenShape, kSymbolCount> t{};
  t[0] = {1, 0};
  for (int token = 1; token < kEscapeToken; ++token) {
    const int k = (token + 1) / 2;
    const int top = (token + 1) & 1;
    t[static_cast<std::size_t>(token)] = {static_cast<std::uint32_t>((2 + top) << (k - 1)), k - 1};
  }
  t[kEscapeToken] = {static_cast<std::uint32_t>(kEscapeBase), 0};
  return t;
}();

inline std::uint64_t magnitude_of_value(std::int64_t value) {
  return value < 0 ? 0 - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value);
}

// The token of a nonzero value.
inline int token_of(std::int64_t value) {
  const std::uint64_t magnitude = magnitude_of_value(value);
  if (magnitude < 2) return 0;
  if (magnitude > kEscapeBase) return kEscapeToken;
  const int k = static_cast<int>(std::bit_width(magnitude)) - 1;
  return 2 * k - 1 + static_cast<int>((magnitude >> (k - 1)) & 1);
}

// Precondition: |value| < 2^(kMaxIntClass + 1).
inline void encode_int(RangeEncoder& rc, IntModel& model, std::int64_t value) {
  rc.encode(model.nonzero, value != 0);
  if (value == 0) return;
  const int token = token_of(value);
  const std::uint64_t magnitude = magnitude_of_value(value);
  rc.encode_symbol(model.token, token);
  rc.encode(model.negative, value < 0);
  const TokenShape& shape = kTokenShape[static_cast<std::size_t>(token)];
  if (token != kEscapeToken) {
    rc.encode_raw(static_cast<std::uint32_t>(magnitude - shape.base), shape.raw);
    return;
  }
  rc.encode_raw(0, 0);  // the decoder reads the token's (empty) raw bits first
  const std::uint64_t rest = magnitude - kEscapeBase;
  const int k = static_cast<int>(std::bit_width(rest)) - 1;
  rc.encode_symbol(model.escape_class, k < 15 ? k : 15);
  if (k >= 15) rc.encode_raw(static_cast<std::uint32_t>(k - 15), kEscapeClassExtraBits);
  for (int done = 0; done < k;) {
    const int chunk = k - done < 16 ? k - done : 16;
    done += chunk;
    rc.encode_raw(static_cast<std::uint32_t>((rest >> (k - done)) & ((1u << chunk) - 1)), chunk);
  }
}

// Rare (|v| >= 256), so kept out of decode_int's callers. Returns the magnitude.
[[gnu::noinline]] inline std::uint64_t decode_escape(RangeDecoder& rc, IntModel& model) {
  int k = rc.decode_symbol(model.escape_class);
  if (k == 15) k += static_cast<int>(rc.decode_raw(kEscapeClassExtraBits));
  // Beyond kMaxIntClass only a damaged stream goes: keep the value bounded.
  k = k < wire::kMaxIntClass ? k : wire::kMaxIntClass;
  std::uint64_t rest = 1;
  for (int done = 0; done < k;) {
    const int chunk = k - done < 16 ? k - done : 16;
    done += chunk;
    rest = (rest << chunk) | rc.decode_raw(chunk);
  }
  return rest + kEscapeBase;
}

inline std::int64_t decode_int(RangeDecoder& rc, IntModel& model) {
  if (!rc.decode(model.nonzero)) return 0;
  const int token = rc.decode_symbol(model.token);
  const auto negative = static_cast<std::uint64_t>(rc.decode(model.negative));
  const TokenShape& shape = kTokenShape[static_cast<std::size_t>(token)];
  std::uint64_t magnitude = shape.base + rc.decode_raw(shape.raw);
  if (token == kEscapeToken) [[unlikely]]
    magnitude = decode_escape(rc, model);
  // -magnitude when negative, without a branch on the sign.
  return static_cast<std::int64_t>((magnitude ^ (0 - negative)) + negative);
}

// What encode_int would cost now, in 1/256 bit (the models are not changed).
inline std::uint32_t int_cost_q8(const IntModel& model, std::int64_t value) {
  if (value == 0) return bit_cost_q8(model.nonzero, 0);
  const int token = token_of(value);
  const std::uint32_t cost = bit_cost_q8(model.nonzero, 1) + symbol_cost_q8(model.token, token) +
                             bit_cost_q8(model.negative, value < 0);
  if (token != kEscapeToken)
    return cost + static_cast<std::uint32_t>(kTokenShape[static_cast<std::size_t>(token)].raw) *
                      kBypassCostQ8;
  const std::uint64_t rest = magnitude_of_value(value) - kEscapeBase;
  const int k = static_cast<int>(std::bit_width(rest)) - 1;
  return cost + symbol_cost_q8(model.escape_class, k < 15 ? k : 15) +
         static_cast<std::uint32_t>(k + (k >= 15 ? kEscapeClassExtraBits : 0)) * kBypassCostQ8;
}

// The least int_cost_q8(model, v) over every v (the bound the encoder's search prunes with).
std::uint32_t int_cost_floor_q8(const IntModel& model);

// A symbol model from weights (any scale): each symbol gets floor_share / 16 of the total
// on top (and keeps at least 1/32768); count is the model's maturity.
SymbolModel symbol_model_from(const std::array<double, kSymbolCount>& weight, double floor_share,
                              std::uint16_t count);
BitModel bit_model_from(double zero, double one, double floor_share, std::uint16_t count);

// An integer model from a distribution: mass(lo, hi) is the weight of the values in
// [lo, hi] (any scale); floor_share and count as in symbol_model_from, for all three models.
template <class Mass>
IntModel int_model_from(const Mass& mass, double floor_share, std::uint16_t count) {
  std::array<double, kSymbolCount> token{};
  const std::int64_t far = std::int64_t{1} << (wire::kMaxIntClass + 1);
  for (int t = 0; t < kEscapeToken; ++t) {
    const TokenShape& s = kTokenShape[static_cast<std::size_t>(t)];
    const auto lo = static_cast<std::int64_t>(s.base);
    const std::int64_t hi = lo + (std::int64_t{1} << s.raw) - 1;
    token[static_cast<std::size_t>(t)] = mass(lo, hi) + mass(-hi, -lo);
  }
  const auto first = static_cast<std::int64_t>(kEscapeBase) + 1;
  token[kEscapeToken] = mass(first, far) + mass(-far, -first);
  std::array<double, kSymbolCount> escape{};
  for (int k = 0; k < kSymbolCount; ++k) {
    const std::int64_t lo = first - 1 + (std::int64_t{1} << k);
    const std::int64_t hi = k == 15 ? far : lo + (std::int64_t{1} << k) - 1;
    escape[static_cast<std::size_t>(k)] = mass(lo, hi) + mass(-hi, -lo);
  }
  IntModel model;
  const double positive = mass(1, far);
  const double negative = mass(-far, -1);
  model.nonzero = bit_model_from(mass(0, 0), positive + negative, floor_share, count);
  model.token = symbol_model_from(token, floor_share, count);
  model.escape_class = symbol_model_from(escape, floor_share, count);
  model.negative = bit_model_from(positive, negative, floor_share, count);
  return model;
}

}  // namespace fapx::codec

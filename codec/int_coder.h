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

// The zero split fused into the token (experiment D): symbol 0 is the value 0 with P(0)
// from a binary model, symbols 1..15 the nonzero tokens with a conditional CDF scaled by
// 1 - P(0); one search decodes both, and the conditional adapts only on nonzero values.
struct ZeroSplit {
  BitModel zero;  // p0 = P(value == 0)
  // Conditional CDF over the 15 nonzero tokens, cond[j] in [j, 32753 + j], cond[0] = 0,
  // cond[15] = 32768.
  std::array<std::uint16_t, 16> cond = [] {
    std::array<std::uint16_t, 16> c{};
    for (int j = 0; j < 16; ++j)
      c[static_cast<std::size_t>(j)] =
          static_cast<std::uint16_t>(j == 15 ? 32768 : j + (j * (kSymbolOne - 15)) / 15);
    return c;
  }();
  std::uint16_t count = 0;

  std::uint32_t zero15() const {
    const std::uint32_t z = model_p0() >> 1;
    return z < 1 ? 1 : z > kSymbolOne - 16 ? kSymbolOne - 16 : z;
  }
  std::uint32_t model_p0() const { return zero.p0; }
  // e[0..16], the CDF of the 16 symbols.
  void effective(std::uint16_t* e) const {
    const std::uint32_t z = zero15();
    const std::uint32_t twice_rest = 2 * (kSymbolOne - 15 - z);
    e[0] = 0;
#if defined(__SSE2__)
    const __m128i base_lo = _mm_add_epi16(_mm_set1_epi16(static_cast<short>(z)),
                                          _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7));
    const __m128i base_hi = _mm_add_epi16(_mm_set1_epi16(static_cast<short>(z)),
                                          _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15));
    const __m128i scale = _mm_set1_epi16(static_cast<short>(twice_rest));
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cond.data()));
    const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cond.data() + 8));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(e + 1),
                     _mm_add_epi16(base_lo, _mm_mulhi_epu16(lo, scale)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(e + 9),
                     _mm_add_epi16(base_hi, _mm_mulhi_epu16(hi, scale)));
#else
    for (std::uint32_t j = 0; j < 16; ++j)
      e[j + 1] = static_cast<std::uint16_t>(z + j + ((cond[j] * twice_rest) >> 16));
#endif
  }
  // After symbol s (0: zero): the zero model always, the conditional only when s > 0
  // (masked, no branch).
  void update(int s) {
    const std::uint32_t nonzero = s != 0;
    zero.update(static_cast<int>(nonzero));
    const int shift = kSymbolShift[count];
    count = static_cast<std::uint16_t>(count + (nonzero & (count < kSymbolMaturedCount)));
    const int t = s - 1;
#if defined(__SSE2__)
    const __m128i mask = _mm_set1_epi16(static_cast<short>(0 - nonzero));
    const __m128i token = _mm_set1_epi16(static_cast<short>(t));
    const __m128i room = _mm_set1_epi16(static_cast<short>(kSymbolOne - 15));
    const __m128i count_reg = _mm_cvtsi32_si128(shift);
    auto step = [&](std::uint16_t* at, __m128i index) {
      const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
      const __m128i above = _mm_cmpgt_epi16(index, token);
      const __m128i target = _mm_add_epi16(index, _mm_and_si128(above, room));
      const __m128i moved = _mm_and_si128(_mm_sra_epi16(_mm_sub_epi16(target, c), count_reg), mask);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(at), _mm_add_epi16(c, moved));
    };
    step(cond.data(), _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7));
    step(cond.data() + 8, _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15));
#else
    if (!nonzero) return;
    for (int i = 1; i < 15; ++i) {
      const int c = cond[static_cast<std::size_t>(i)];
      const int target = i > t ? i + static_cast<int>(kSymbolOne - 15) : i;
      cond[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(c + ((target - c) >> shift));
    }
#endif
  }
};

struct IntModel {
  ZeroSplit token;  // symbol 0: zero; 1..15: nonzero tokens
  BitModel negative;
  SymbolModel escape_class;  // bit_width(|v| - 255) - 1, 15 meaning 15 or more
};

inline constexpr int kEscapeToken = kSymbolCount - 1;
inline constexpr std::uint64_t kEscapeBase = 255;  // escaped: |v| - 255 >= 1
inline constexpr int kEscapeClassExtraBits = 5;    // class - 15 after class token 15

struct TokenShape {
  std::uint32_t base;  // least magnitude of the symbol
  int raw;             // raw bits after it (magnitude - base)
};
// Symbol 0: 0; 1: 1; then two per Exp-Golomb class k = 1..6 (top mantissa bit 0, 1): 2, 3,
// 4..5, ..., 96..127; 14: 128..255; 15 escapes.
inline constexpr std::array<TokenShape, kSymbolCount> kTokenShape = [] {
  std::array<TokenShape, kSymbolCount> t{};
  t[0] = {0, 0};
  t[1] = {1, 0};
  for (int symbol = 2; symbol < 14; ++symbol) {
    const int k = symbol / 2;
    const int top = symbol & 1;
    t[static_cast<std::size_t>(symbol)] = {static_cast<std::uint32_t>((2 + top) << (k - 1)), k - 1};
  }
  t[14] = {128, 7};
  t[kEscapeToken] = {static_cast<std::uint32_t>(kEscapeBase), 0};
  return t;
}();

inline std::uint64_t magnitude_of_value(std::int64_t value) {
  return value < 0 ? 0 - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value);
}

inline int token_of(std::int64_t value) {
  const std::uint64_t magnitude = magnitude_of_value(value);
  if (magnitude < 2) return static_cast<int>(magnitude);
  if (magnitude > kEscapeBase) return kEscapeToken;
  if (magnitude >= 128) return 14;
  const int k = static_cast<int>(std::bit_width(magnitude)) - 1;
  return 2 * k + static_cast<int>((magnitude >> (k - 1)) & 1);
}

// Precondition: |value| < 2^(kMaxIntClass + 1).
inline void encode_int(RangeEncoder& rc, IntModel& model, std::int64_t value) {
  const int token = token_of(value);
  const std::uint64_t magnitude = magnitude_of_value(value);
  std::array<std::uint16_t, 24> e{};
  model.token.effective(e.data());
  rc.encode_cdf_symbol(e[static_cast<std::size_t>(token)],
                       static_cast<std::uint32_t>(e[static_cast<std::size_t>(token) + 1]) -
                           e[static_cast<std::size_t>(token)]);
  model.token.update(token);
  rc.encode_if(model.negative, token != 0, value < 0);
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
  alignas(16) std::uint16_t e[24];
  model.token.effective(e);
  const int token = rc.decode_cdf_symbol(e);
  model.token.update(token);
  const auto negative = static_cast<std::uint64_t>(rc.decode_if(model.negative, token != 0));
  const TokenShape& shape = kTokenShape[static_cast<std::size_t>(token)];
  std::uint64_t magnitude = shape.base + rc.decode_raw(shape.raw);
  if (token == kEscapeToken) [[unlikely]]
    magnitude = decode_escape(rc, model);
  // -magnitude when negative, without a branch on the sign.
  return static_cast<std::int64_t>((magnitude ^ (0 - negative)) + negative);
}

inline std::uint32_t token_cost_q8(const ZeroSplit& model, int token) {
  std::array<std::uint16_t, 24> e{};
  model.effective(e.data());
  return tell_cost_symbol(static_cast<std::uint32_t>(e[static_cast<std::size_t>(token) + 1]) -
                          e[static_cast<std::size_t>(token)]);
}

// What encode_int would cost now, in 1/256 bit (the models are not changed).
inline std::uint32_t int_cost_q8(const IntModel& model, std::int64_t value) {
  const int token = token_of(value);
  std::uint32_t cost = token_cost_q8(model.token, token);
  if (token == 0) return cost;
  cost += bit_cost_q8(model.negative, value < 0);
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
ZeroSplit zero_split_from(double zero, const std::array<double, 15>& nonzero, double floor_share,
                          std::uint16_t count);

template <class Mass>
IntModel int_model_from(const Mass& mass, double floor_share, std::uint16_t count) {
  std::array<double, 15> token{};
  const std::int64_t far = std::int64_t{1} << (wire::kMaxIntClass + 1);
  for (int t = 1; t < kEscapeToken; ++t) {
    const TokenShape& s = kTokenShape[static_cast<std::size_t>(t)];
    const auto lo = static_cast<std::int64_t>(s.base);
    const std::int64_t hi = lo + (std::int64_t{1} << s.raw) - 1;
    token[static_cast<std::size_t>(t - 1)] = mass(lo, hi) + mass(-hi, -lo);
  }
  const auto first = static_cast<std::int64_t>(kEscapeBase) + 1;
  token[14] = mass(first, far) + mass(-far, -first);
  std::array<double, kSymbolCount> escape{};
  for (int k = 0; k < kSymbolCount; ++k) {
    const std::int64_t lo = first - 1 + (std::int64_t{1} << k);
    const std::int64_t hi = k == 15 ? far : lo + (std::int64_t{1} << k) - 1;
    escape[static_cast<std::size_t>(k)] = mass(lo, hi) + mass(-hi, -lo);
  }
  IntModel model;
  model.token = zero_split_from(mass(0, 0), token, floor_share, count);
  model.escape_class = symbol_model_from(escape, floor_share, count);
  model.negative = bit_model_from(mass(1, far), mass(-far, -1), floor_share, count);
  return model;
}

}  // namespace fapx::codec

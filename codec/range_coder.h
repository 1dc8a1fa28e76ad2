// The adaptive range coder of .fapx payloads (spec/bitstream.md, section 5): binary
// symbols (BitModel) and 16-ary symbols (CdfModel), one encoder and its mirrored decoder.
// Both count their renormalisations, so tell_q8() (bits used so far, in 1/256 bit) is the
// same number on both sides after the same symbols: that is what per-syntax-element
// accounting rests on.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "codec/wire.h"

namespace fapx::codec {

inline constexpr std::uint32_t kProbOne = 1u << wire::kProbBits;

// Adaptation: fast while a context is young, then settles at 1/32 per symbol.
inline constexpr std::array<std::uint8_t, 12> kAdaptShift = {1, 2, 2, 3, 3, 3, 4, 4, 4, 4, 4, 4};
inline constexpr std::uint8_t kMaturedCount = 11;

// P(bit == 0) in 1/65536, kept inside [3, 65533] by the update rule.
struct BitModel {
  std::uint16_t p0 = kProbOne / 2;
  std::uint8_t count = 0;

  // Written as selects, not branches: the bit is what the coder cannot predict.
  void update(int bit) {
    const int shift = kAdaptShift[count];
    count = static_cast<std::uint8_t>(count + (count < kMaturedCount));
    const std::uint32_t p = p0;
    const std::uint32_t down = p - (p >> shift);
    const std::uint32_t up = p + ((kProbOne - p) >> shift);
    p0 = static_cast<std::uint16_t>(bit ? down : up);
  }
};

// A model starting from a prior: zeros of ones observed (plus one each), with a maturity
// that grows with the evidence so strong priors adapt slowly.
BitModel model_from_counts(std::uint64_t zeros, std::uint64_t ones);

// A 16-symbol adaptive model: cum[s] = P(symbol < s) in 1/32768 (cum[0] = 0, 32768 past
// the last symbol). Every symbol keeps at least kCdfFloor, so none becomes uncodable.
inline constexpr int kCdfBits = 15;
inline constexpr int kCdfSymbols = 16;
inline constexpr std::uint32_t kCdfTotal = 1u << kCdfBits;
inline constexpr std::uint32_t kCdfFloor = 4;
// Adaptation, as for BitModel: fast while young, then 1/16 of the way per symbol.
inline constexpr std::array<std::uint8_t, 12> kCdfShift = {1, 2, 2, 3, 3, 3, 4, 4, 4, 4, 4, 4};
inline constexpr std::uint8_t kCdfMaturedCount = 11;

// Where cum[i] moves after a symbol: down to its floor for i <= symbol, up to its ceiling
// for i > symbol. In terms of cum[i] - kCdfFloor x i both are the plain targets 0 and
// 32768 - 16 x kCdfFloor, so the floors hold and the order of cum is kept.
inline constexpr std::array<std::uint16_t, kCdfSymbols> kCdfDownTarget = [] {
  std::array<std::uint16_t, kCdfSymbols> t{};
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<std::uint16_t>(kCdfFloor * i);
  return t;
}();
inline constexpr std::array<std::uint16_t, kCdfSymbols> kCdfUpTarget = [] {
  std::array<std::uint16_t, kCdfSymbols> t{};
  for (std::size_t i = 0; i < t.size(); ++i)
    t[i] = static_cast<std::uint16_t>(kCdfTotal - kCdfFloor * (kCdfSymbols - i));
  return t;
}();

struct CdfModel {
  alignas(16) std::array<std::uint16_t, kCdfSymbols> cum{};
  std::uint8_t count = 0;

  std::uint32_t low(int symbol) const { return cum[static_cast<std::size_t>(symbol)]; }
  std::uint32_t freq(int symbol) const {
    const std::uint32_t high =
        symbol + 1 < kCdfSymbols ? cum[static_cast<std::size_t>(symbol) + 1] : kCdfTotal;
    return high - low(symbol);
  }

  // cum[i] += (target[i] - cum[i]) >> shift, with an arithmetic (flooring) shift.
  void update(int symbol) {
    const int shift = kCdfShift[count];
    count = static_cast<std::uint8_t>(count + (count < kCdfMaturedCount));
#if defined(__SSE2__)
    const __m128i lanes_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
    const __m128i lanes_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
    const __m128i which = _mm_set1_epi16(static_cast<short>(symbol));
    const __m128i count_shift = _mm_cvtsi32_si128(shift);
    auto step = [&](std::size_t at, __m128i lanes) {
      auto* where = reinterpret_cast<__m128i*>(cum.data() + at);
      const __m128i up = _mm_cmpgt_epi16(lanes, which);
      const __m128i down_target =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(kCdfDownTarget.data() + at));
      const __m128i up_target =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(kCdfUpTarget.data() + at));
      const __m128i target =
          _mm_or_si128(_mm_and_si128(up, up_target), _mm_andnot_si128(up, down_target));
      const __m128i value = _mm_loadu_si128(where);
      // Both lie in [0, 32767]: the difference fits a signed 16-bit lane.
      const __m128i delta = _mm_sra_epi16(_mm_sub_epi16(target, value), count_shift);
      _mm_storeu_si128(where, _mm_add_epi16(value, delta));
    };
    step(0, lanes_lo);
    step(8, lanes_hi);
#else
    for (std::size_t i = 0; i < cum.size(); ++i) {
      const int target = static_cast<int>(i) > symbol ? kCdfUpTarget[i] : kCdfDownTarget[i];
      cum[i] = static_cast<std::uint16_t>(cum[i] + ((target - cum[i]) >> shift));
    }
#endif
  }

  // The symbol s with cum[s] <= v < cum[s + 1] (v < 32768).
  int find(std::uint32_t v) const {
#if defined(__SSE2__)
    const __m128i value = _mm_set1_epi16(static_cast<short>(v));
    const __m128i above_lo =
        _mm_cmpgt_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(cum.data())), value);
    const __m128i above_hi =
        _mm_cmpgt_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(cum.data() + 8)), value);
    const auto above =
        static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(above_lo, above_hi)));
    // cum is increasing: the lanes above v are a suffix, and lane 0 (0) never is.
    return std::countr_zero(above | 0x10000u) - 1;
#else
    int s = 0;
    while (s + 1 < kCdfSymbols && cum[static_cast<std::size_t>(s) + 1] <= v) ++s;
    return s;
#endif
  }
};

// A model whose initial probabilities are proportional to weights (at least one nonzero).
constexpr CdfModel cdf_from_weights(const std::array<std::uint32_t, kCdfSymbols>& weights) {
  std::uint64_t total = 0;
  for (std::uint32_t w : weights) total += w;
  const std::uint64_t free_total = kCdfTotal - kCdfSymbols * kCdfFloor;
  CdfModel model;
  std::uint64_t below = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    model.cum[i] =
        static_cast<std::uint16_t>((below * free_total + total / 2) / total + kCdfFloor * i);
    below += weights[i];
  }
  return model;
}

// -log2(p) in 1/256 bit for p = index / 1024 (index 1..1023); the encoder's rate estimates.
std::array<std::uint16_t, 1024> make_cost_table();
inline const std::array<std::uint16_t, 1024> kCostTable = make_cost_table();
inline std::uint32_t bit_cost_q8(const BitModel& model, int bit) {
  const std::uint32_t p = bit ? kProbOne - model.p0 : model.p0;
  std::uint32_t index = p >> 6;
  if (index == 0) index = 1;
  return kCostTable[index];
}
inline constexpr std::uint32_t kBypassCostQ8 = 256;

// log2(1 + i / 256) in 1/256 bit, i = 0..255.
std::array<std::uint16_t, 256> make_mantissa_log_table();
inline const std::array<std::uint16_t, 256> kMantissaLog = make_mantissa_log_table();
// log2(range) in 1/256 bit (range >= 2^24, as in the coders).
inline std::uint32_t log2_q8(std::uint32_t range) {
  const int exponent = 31 - std::countl_zero(range);
  const std::uint32_t mantissa = (range >> (exponent - 8)) & 0xFF;
  return static_cast<std::uint32_t>(exponent) * 256 + kMantissaLog[mantissa];
}

// log2(x) in 1/256 bit for any x >= 1 (to the 8 bits of mantissa the table holds).
inline std::uint32_t log2_any_q8(std::uint32_t x) {
  const int exponent = 31 - std::countl_zero(x);
  const std::uint32_t mantissa = (exponent >= 8 ? x >> (exponent - 8) : x << (8 - exponent)) & 0xFF;
  return static_cast<std::uint32_t>(exponent) * 256 + kMantissaLog[mantissa];
}
// What coding symbol would cost now, in 1/256 bit: -log2(freq / 32768).
inline std::uint32_t symbol_cost_q8(const CdfModel& model, int symbol) {
  return kCdfBits * 256 - log2_any_q8(model.freq(symbol));
}

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<std::uint8_t>& out) : out_(&out), start_size_(out.size()) {}

  void encode(BitModel& model, int bit) {
    const std::uint32_t bound = (range_ >> wire::kProbBits) * model.p0;
    if (bit) {
      low_ += bound;
      range_ -= bound;
    } else {
      range_ = bound;
    }
    model.update(bit);
    normalize();
  }
  void encode_bypass(int bit) {
    range_ >>= 1;
    if (bit) low_ += range_;
    normalize();
  }
  // The last symbol takes what the 15-bit scaling leaves of the range.
  void encode(CdfModel& model, int symbol) {
    const std::uint32_t unit = range_ >> kCdfBits;
    const std::uint32_t below = unit * model.low(symbol);
    low_ += below;
    range_ = symbol + 1 < kCdfSymbols ? unit * model.freq(symbol) : range_ - below;
    model.update(symbol);
    normalize();
  }
  // Bits written so far (what a decoder will have read after the same symbols), 1/256 bit.
  std::uint64_t tell_q8() const { return (8 * shifts_ + 32) * 256 - log2_q8(range_); }
  // Ends the payload: the shortest byte string that decodes to the same symbols when the
  // decoder reads zeros past its end.
  void finish();

 private:
  void normalize() {
    while (range_ < wire::kTopValue) {
      range_ <<= 8;
      ++shifts_;
      shift_low();
    }
  }
  void shift_low();
  void emit(std::uint8_t byte) {
    // The first byte of this coder is always 0 (the interval starts inside [0, 1)):
    // the decoder does not need it.
    if (first_byte_) {
      first_byte_ = false;
      return;
    }
    out_->push_back(byte);
  }

  std::vector<std::uint8_t>* out_;
  std::size_t start_size_ = 0;
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  std::uint64_t shifts_ = 0;
  bool first_byte_ = true;
};

class RangeDecoder {
 public:
  RangeDecoder(const std::uint8_t* begin, const std::uint8_t* end) : p_(begin), end_(end) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }

  int decode(BitModel& model) {
    const std::uint32_t bound = (range_ >> wire::kProbBits) * model.p0;
    const int bit = code_ >= bound;
    // Selects rather than a branch on the decoded bit (a mispredicted branch per bin).
    code_ -= bit ? bound : 0u;
    range_ = bit ? range_ - bound : bound;
    model.update(bit);
    normalize();
    return bit;
  }
  int decode(CdfModel& model) {
    const std::uint32_t unit = range_ >> kCdfBits;
    // code_ < range_ on a good stream, so the quotient is below 32768; the clamp keeps a
    // damaged one inside the model (corrupt() reports it at the end).
    const std::uint32_t v = std::min(code_ / unit, kCdfTotal - 1);
    const int symbol = model.find(v);
    const std::uint32_t below = unit * model.low(symbol);
    code_ -= below;
    range_ = symbol + 1 < kCdfSymbols ? unit * model.freq(symbol) : range_ - below;
    model.update(symbol);
    normalize();
    return symbol;
  }
  int decode_bypass() {
    range_ >>= 1;
    int bit = 0;
    if (code_ >= range_) {
      code_ -= range_;
      bit = 1;
    }
    normalize();
    return bit;
  }
  std::uint64_t tell_q8() const { return (8 * shifts_ + 32) * 256 - log2_q8(range_); }
  // True when the code value left the coder's interval: the payload cannot have come
  // from RangeEncoder (a damaged stream).
  bool corrupt() const { return code_ >= range_; }

 private:
  void normalize() {
    while (range_ < wire::kTopValue) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
      ++shifts_;
    }
  }
  std::uint32_t next_byte() { return p_ < end_ ? *p_++ : 0u; }

  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint32_t code_ = 0;
  std::uint64_t shifts_ = 0;
};

}  // namespace fapx::codec

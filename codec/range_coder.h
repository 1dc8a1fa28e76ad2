// The entropy coder of .fapx payloads (spec/entropy-coding.md): rANS (range asymmetric
// numeral systems) with one 32-bit state and 16-bit renormalisation, over adaptive models of
// two kinds, binary (BitModel, 16-bit probabilities) and 16-ary (SymbolModel, a 15-bit CDF
// searched and adapted with SIMD), plus raw bits.
//
// The decoder is branch-free per symbol: no division, no loop, no exit that depends on
// the data. The encoder runs the models forward, keeps (start, frequency) of every symbol
// and writes the payload in reverse when it is finished (a packet is written when complete
// anyway). Both sides add up the same per-symbol costs, so tell_q8() (bits so far, in 1/256
// bit) is the same number on both sides after the same symbols: that is what
// per-syntax-element accounting rests on.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "codec/wire.h"

namespace fapx::codec {

inline constexpr std::uint32_t kProbOne = 1u << wire::kProbBits;
inline constexpr std::uint32_t kSymbolOne = 1u << wire::kSymbolProbBits;
inline constexpr int kSymbolCount = 16;

// Adaptation: fast while a context is young, then settles at 1/16 per symbol.
inline constexpr std::array<std::uint8_t, 12> kAdaptShift = {1, 2, 2, 3, 3, 3, 4, 4, 4, 4, 4, 4};
inline constexpr std::uint16_t kMaturedCount = 11;

// P(bit == 0) in 1/65536, kept inside [3, 65533] by the update rule.
struct BitModel {
  std::uint16_t p0 = kProbOne / 2;
  std::uint16_t count = 0;  // not a char type: stores to it cannot alias the coder state

  // Written as selects, not branches: the bit is what the coder cannot predict.
  void update(int bit) {
    const int shift = kAdaptShift[count];
    count = static_cast<std::uint16_t>(count + (count < kMaturedCount));
    const std::uint32_t p = p0;
    const std::uint32_t down = p - (p >> shift);
    const std::uint32_t up = p + ((kProbOne - p) >> shift);
    const std::uint32_t one = 0u - static_cast<std::uint32_t>(bit);  // all ones when bit
    p0 = static_cast<std::uint16_t>((down & one) | (up & ~one));
  }
};

// A model starting from a prior: zeros of ones observed (plus one each), with a maturity
// that grows with the evidence so strong priors adapt slowly.
BitModel model_from_counts(std::uint64_t zeros, std::uint64_t ones);

// Adaptation of the 16-ary models (spec/entropy-coding.md 3): the same schedule in spirit as
// the binary one, settling at 1/32 (measured on the real tracks: see codec/README.md).
inline constexpr std::array<std::uint8_t, 16> kSymbolShift = {1, 2, 2, 3, 3, 3, 3, 4,
                                                              4, 4, 4, 4, 4, 4, 4, 5};
inline constexpr std::uint16_t kSymbolMaturedCount = 15;

// A 16-ary adaptive distribution: cdf[s] = P(symbol < s) in 1/32768, cdf[0] = 0,
// cdf[16] = 32768, every symbol at least 1/32768 (cdf[s + 1] - cdf[s] >= 1).
struct SymbolModel {
  std::array<std::uint16_t, kSymbolCount + 2> cdf = uniform_cdf();  // [17]: padding
  std::uint16_t count = 0;

  static constexpr std::array<std::uint16_t, kSymbolCount + 2> uniform_cdf() {
    std::array<std::uint16_t, kSymbolCount + 2> c{};
    for (int s = 0; s <= kSymbolCount; ++s)
      c[static_cast<std::size_t>(s)] = static_cast<std::uint16_t>(s * (kSymbolOne / kSymbolCount));
    return c;
  }
  std::uint32_t start(int s) const { return cdf[static_cast<std::size_t>(s)]; }
  std::uint32_t frequency(int s) const {
    return static_cast<std::uint32_t>(cdf[static_cast<std::size_t>(s) + 1]) -
           cdf[static_cast<std::size_t>(s)];
  }
  // Moves the CDF towards the symbol: every cdf[i] with i <= s towards i (the least it may
  // be), every cdf[i] with i > s towards 32768 - 16 + i (the most), by 2^-shift of the gap.
  void update(int s);
};

// The binary models' probabilities and the symbol models' frequencies cost -log2(p);
// in 1/256 bit, p = index / 1024 (index 1..1023; 0 is priced as 16 bits).
std::array<std::uint16_t, 1024> make_cost_table();
inline const std::array<std::uint16_t, 1024> kCostTable = make_cost_table();
inline std::uint32_t bit_cost_q8(const BitModel& model, int bit) {
  const std::uint32_t p = bit ? kProbOne - model.p0 : model.p0;
  std::uint32_t index = p >> 6;
  if (index == 0) index = 1;
  return kCostTable[index];
}
// What coding symbol s costs now, in 1/256 bit.
inline std::uint32_t symbol_cost_q8(const SymbolModel& model, int s) {
  return kCostTable[model.frequency(s) >> (wire::kSymbolProbBits - 10)];
}
inline constexpr std::uint32_t kBypassCostQ8 = 256;

// What tell_q8() adds for a binary symbol of frequency freq (1/65536) and for a 16-ary one
// of frequency freq (1/32768): the same table, so both sides count alike.
inline std::uint32_t tell_cost_bit(std::uint32_t freq) { return kCostTable[freq >> 6]; }
inline std::uint32_t tell_cost_symbol(std::uint32_t freq) {
  return kCostTable[freq >> (wire::kSymbolProbBits - 10)];
}

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<std::uint8_t>& out) : out_(&out) {}

  void encode(BitModel& model, int bit) {
    const std::uint32_t p0 = model.p0;
    const std::uint32_t start = bit ? p0 : 0u;
    const std::uint32_t freq = bit ? kProbOne - p0 : p0;
    push(start, freq, wire::kProbBits);
    tell_ += tell_cost_bit(freq);
    model.update(bit);
  }
  // A 16-ary symbol of start and frequency in 1/32768 (a CDF the caller computed).
  void encode_cdf_symbol(std::uint32_t start, std::uint32_t freq) {
    push(start, freq, wire::kSymbolProbBits);
    tell_ += tell_cost_symbol(freq);
  }
  void encode_symbol(SymbolModel& model, int s) {
    const std::uint32_t freq = model.frequency(s);
    push(model.start(s), freq, wire::kSymbolProbBits);
    tell_ += tell_cost_symbol(freq);
    model.update(s);
  }
  // RangeDecoder::decode_if: a certain symbol when not coded (it still takes its turn).
  void encode_if(BitModel& model, bool coded, int bit) {
    if (coded) {
      encode(model, bit);
    } else {
      push(0, kProbOne, wire::kProbBits);
    }
  }
  // count (0..16) raw bits of value, as one symbol of frequency 2^(16 - count) (count 0: a
  // certain symbol, which leaves the state as it is but takes its turn).
  void encode_raw(std::uint32_t value, int count) {
    const std::uint32_t freq = 1u << (16 - count);
    push(value * freq, freq, 16);
    tell_ += static_cast<std::uint32_t>(count) * 256;
  }
  void encode_bypass(int bit) { encode_raw(static_cast<std::uint32_t>(bit), 1); }
  // Bits of the symbols so far (what a decoder will have counted after them), 1/256 bit.
  std::uint64_t tell_q8() const { return tell_; }
  // Writes the payload: the final state (4 bytes) and the renormalisation words, in the
  // order the decoder reads them.
  void finish();

 private:
  struct Op {
    std::uint32_t start;
    std::uint32_t freq;
    std::uint32_t bits;  // precision of start and freq
  };
  void push(std::uint32_t start, std::uint32_t freq, std::uint32_t bits) {
    ops_.push_back({start, freq, bits});
  }

  std::vector<std::uint8_t>* out_;
  std::vector<Op> ops_;
  std::uint64_t tell_ = 0;
};

class RangeDecoder {
 public:
  RangeDecoder(const std::uint8_t* begin, const std::uint8_t* end) : p_(begin), end_(end) {
    const std::uint32_t low = next_word();
    state_ = low | (next_word() << 16);
    if constexpr (wire::kAnsStates == 2) {
      const std::uint32_t low2 = next_word();
      other_ = low2 | (next_word() << 16);
    }
  }

  int decode(BitModel& model) {
    const std::uint32_t slot = state_ & (kProbOne - 1);
    const std::uint32_t p0 = model.p0;
    const auto bit = static_cast<std::uint32_t>(slot >= p0);
    // Masks rather than a branch on the decoded bit (a mispredicted branch per bin).
    const std::uint32_t one = 0u - bit;
    const std::uint32_t start = p0 & one;
    const std::uint32_t freq = p0 + ((kProbOne - 2 * p0) & one);
    state_ = freq * (state_ >> wire::kProbBits) + slot - start;
    tell_ += tell_cost_bit(freq);
    renormalize();
    model.update(static_cast<int>(bit));
    return static_cast<int>(bit);
  }
  // A binary symbol that is only coded when `coded`: otherwise a certain symbol (frequency
  // 65536, start 0, which leaves the state unchanged), 0 returned and the model untouched.
  // No branch on `coded`, which the data decides.
  int decode_if(BitModel& model, bool coded) {
    const std::uint32_t keep = 0u - static_cast<std::uint32_t>(coded);
    const std::uint32_t slot = state_ & (kProbOne - 1);
    const std::uint32_t p0 = (model.p0 & keep) | (kProbOne & ~keep);
    const auto bit = static_cast<std::uint32_t>(slot >= p0);
    const std::uint32_t one = 0u - bit;
    const std::uint32_t start = p0 & one;
    const std::uint32_t freq = p0 + ((kProbOne - 2 * p0) & one);
    state_ = freq * (state_ >> wire::kProbBits) + slot - start;
    tell_ += kCostTable[(freq >> 6) & 1023] & keep;
    renormalize();
    BitModel updated = model;
    updated.update(static_cast<int>(bit));
    model.p0 = static_cast<std::uint16_t>((updated.p0 & keep) | (model.p0 & ~keep));
    model.count = static_cast<std::uint16_t>((updated.count & keep) | (model.count & ~keep));
    return static_cast<int>(bit);
  }
  // A 16-ary symbol of the CDF cdf[0..16] (cdf[0] = 0, cdf[16] = 32768), searched as
  // decode_symbol does; the caller adapts its model.
  int decode_cdf_symbol(const std::uint16_t* cdf) {
    const std::uint32_t slot = state_ & (kSymbolOne - 1);
    const int s = find_in_cdf(cdf, slot);
    const std::uint32_t start = cdf[s];
    const std::uint32_t freq = cdf[s + 1] - start;
    state_ = freq * (state_ >> wire::kSymbolProbBits) + slot - start;
    tell_ += tell_cost_symbol(freq);
    renormalize();
    return s;
  }
  int decode_symbol(SymbolModel& model) {
    const std::uint32_t slot = state_ & (kSymbolOne - 1);
    const int s = find_symbol(model, slot);
    const std::uint32_t start = model.start(s);
    const std::uint32_t freq = model.frequency(s);
    state_ = freq * (state_ >> wire::kSymbolProbBits) + slot - start;
    tell_ += tell_cost_symbol(freq);
    renormalize();
    model.update(s);
    return s;
  }
  // count (0..16) raw bits; count 0 reads nothing and returns 0.
  std::uint32_t decode_raw(int count) {
    const std::uint32_t slot = state_ & 0xFFFFu;
    const int keep = 16 - count;
    const std::uint32_t value = slot >> keep;
    state_ = ((state_ >> 16) << keep) | (slot & ((1u << keep) - 1));
    tell_ += static_cast<std::uint32_t>(count) * 256;
    renormalize();
    return value;
  }
  int decode_bypass() { return static_cast<int>(decode_raw(1)); }
  std::uint64_t tell_q8() const { return tell_; }
  // True unless the payload was used up exactly and the state came back to the encoder's
  // initial one: a payload RangeEncoder did not write (a damaged stream). Call at the end.
  bool corrupt() const {
    return state_ != wire::kAnsStart || other_ != wire::kAnsStart || p_ != end_ || overrun_ != 0;
  }

 private:
  static int find_symbol(const SymbolModel& model, std::uint32_t slot) {
    return find_in_cdf(model.cdf.data(), slot);
  }
  static int find_in_cdf(const std::uint16_t* cdf, std::uint32_t slot) {
#if defined(__SSE2__)
    // cdf[1..16] > slot, as one bit per symbol; the CDF is increasing, so the lowest set
    // bit is the symbol (cdf[16] = 32768 reads as negative and never sets its bit).
    const __m128i v = _mm_set1_epi16(static_cast<short>(slot));
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 1));
    const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 9));
    const auto greater = static_cast<std::uint32_t>(
        _mm_movemask_epi8(_mm_packs_epi16(_mm_cmpgt_epi16(lo, v), _mm_cmpgt_epi16(hi, v))));
    return std::countr_zero(greater | 0x8000u);
#else
    int s = 0;
    for (int i = 1; i < kSymbolCount; ++i) s += cdf[i] <= slot;
    return s;
#endif
  }
  void renormalize() {
    // A word is read when the state fell below kAnsLow and the payload has one left: the
    // encoder started from kAnsStart < kAnsLow, so its first symbols (the decoder's last)
    // grew the state without writing words, and the decoder's state shrinks back to
    // kAnsStart over them (spec/entropy-coding.md 2).
    const bool available = end_ - p_ >= 2;
    const auto need = static_cast<std::uint32_t>(state_ < wire::kAnsLow && available);
    // The load is from a zero pair past the end, so it never reads outside the payload.
    const std::uint8_t* from = available ? p_ : kZeros;
    const std::uint32_t word = from[0] | (static_cast<std::uint32_t>(from[1]) << 8);
    // Shift and mask by the need, not a branch on it (the data decides it).
    state_ = (state_ << (need * 16)) | (word & (0u - need));
    p_ += need * 2;
    // Symbols alternate between the states: independent dependency chains.
    if constexpr (wire::kAnsStates == 2) std::swap(state_, other_);
  }
  std::uint32_t next_word() {
    const bool available = end_ - p_ >= 2;
    const std::uint8_t* from = available ? p_ : kZeros;
    overrun_ |= static_cast<std::uint32_t>(!available);
    p_ += available ? 2 : 0;
    return from[0] | (static_cast<std::uint32_t>(from[1]) << 8);
  }
  static constexpr std::uint8_t kZeros[2] = {0, 0};

  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::uint32_t state_ = 0;                // the state of the next symbol
  std::uint32_t other_ = wire::kAnsStart;  // the other state (kAnsStates == 2)
  std::uint32_t overrun_ = 0;
  std::uint64_t tell_ = 0;
};

inline void SymbolModel::update(int s) {
  const int shift = kSymbolShift[count];
  count = static_cast<std::uint16_t>(count + (count < kSymbolMaturedCount));
#if defined(__SSE2__)
  // Lanes hold cdf[1..16]; lane j's index is j + 1. Target: index for i <= s, index +
  // 32752 for i > s (wrapping 16-bit arithmetic keeps cdf[16] at 32768).
  const __m128i index_lo = _mm_setr_epi16(1, 2, 3, 4, 5, 6, 7, 8);
  const __m128i index_hi = _mm_setr_epi16(9, 10, 11, 12, 13, 14, 15, 16);
  const __m128i symbol = _mm_set1_epi16(static_cast<short>(s));
  const __m128i room = _mm_set1_epi16(static_cast<short>(kSymbolOne - kSymbolCount));
  const __m128i count_reg = _mm_cvtsi32_si128(shift);
  auto step = [&](std::uint16_t* at, __m128i index) {
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
    const __m128i above = _mm_cmpgt_epi16(index, symbol);
    const __m128i target = _mm_add_epi16(index, _mm_and_si128(above, room));
    const __m128i moved = _mm_sra_epi16(_mm_sub_epi16(target, c), count_reg);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(at), _mm_add_epi16(c, moved));
  };
  step(cdf.data() + 1, index_lo);
  step(cdf.data() + 9, index_hi);
#else
  for (int i = 1; i < kSymbolCount; ++i) {
    const int c = cdf[static_cast<std::size_t>(i)];
    const int target = i > s ? i + static_cast<int>(kSymbolOne - kSymbolCount) : i;
    // >> of a negative gap rounds down (C++20), as _mm_sra_epi16 does.
    cdf[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(c + ((target - c) >> shift));
  }
#endif
}

}  // namespace fapx::codec

#include "codec/range_coder.h"

#include "codec/int_coder.h"

#include <algorithm>
#include <cmath>

namespace fapx::codec {

BitModel model_from_counts(std::uint64_t zeros, std::uint64_t ones) {
  BitModel model;
  const double p = (static_cast<double>(zeros) + 1.0) / (static_cast<double>(zeros + ones) + 2.0);
  const double scaled = std::clamp(p * kProbOne, 64.0, static_cast<double>(kProbOne - 64));
  model.p0 = static_cast<std::uint16_t>(std::lround(scaled));
  const std::uint64_t evidence = zeros + ones;
  model.count = evidence >= 64 ? kMaturedCount : evidence >= 16 ? 7 : evidence >= 4 ? 4 : 0;
  return model;
}

std::array<std::uint16_t, 1024> make_cost_table() {
  std::array<std::uint16_t, 1024> t{};
  t[0] = 16 * 256;
  for (int i = 1; i < 1024; ++i)
    t[static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>(std::lround(-std::log2(i / 1024.0) * 256.0));
  return t;
}

void RangeEncoder::finish() {
  // rANS codes the last symbol first; symbol i is on state i % 2 (as the decoder alternates),
  // and the words come out in the reverse of the order the decoder reads them.
  std::vector<std::uint16_t> words;
  words.reserve(ops_.size() / 2 + 2);
  std::array<std::uint32_t, wire::kAnsStates> state;
  state.fill(wire::kAnsStart);
  for (std::size_t i = ops_.size(); i-- > 0;) {
    const Op& op = ops_[i];
    std::uint32_t& x = state[i % wire::kAnsStates];
    // Renormalise so that the state after coding stays below 2^32 (never while it is still
    // below kAnsLow, from the start).
    const std::uint64_t limit = static_cast<std::uint64_t>(op.freq) << (32 - op.bits);
    if (x >= limit) {
      words.push_back(static_cast<std::uint16_t>(x & 0xFFFF));
      x >>= 16;
    }
    x = ((x / op.freq) << op.bits) + x % op.freq + op.start;
  }
  auto put = [this](std::uint32_t word) {
    out_->push_back(static_cast<std::uint8_t>(word & 0xFF));
    out_->push_back(static_cast<std::uint8_t>(word >> 8));
  };
  for (std::uint32_t x : state) {
    put(x & 0xFFFF);
    put(x >> 16);
  }
  for (auto w = words.rbegin(); w != words.rend(); ++w) put(*w);
  ops_.clear();
}

std::uint32_t int_cost_floor_q8(const IntModel& model) {
  const std::uint32_t sign =
      std::min(bit_cost_q8(model.negative, 0), bit_cost_q8(model.negative, 1));
  std::uint32_t best = token_cost_q8(model.token, 0);
  for (int token = 1; token < kEscapeToken; ++token)
    best = std::min(
        best, token_cost_q8(model.token, token) + sign +
                  static_cast<std::uint32_t>(kTokenShape[static_cast<std::size_t>(token)].raw) *
                      kBypassCostQ8);
  std::uint32_t escape = UINT32_MAX;
  for (int k = 0; k < kSymbolCount; ++k)
    escape =
        std::min(escape, symbol_cost_q8(model.escape_class, k) +
                             static_cast<std::uint32_t>(k + (k == 15 ? kEscapeClassExtraBits : 0)) *
                                 kBypassCostQ8);
  return std::min(best, token_cost_q8(model.token, kEscapeToken) + sign + escape);
}

ZeroSplit zero_split_from(double zero, const std::array<double, 15>& nonzero, double floor_share,
                          std::uint16_t count) {
  ZeroSplit model;
  double total = 0;
  for (double w : nonzero) total += std::max(w, 0.0);
  model.zero = bit_model_from(zero, total, floor_share, count);
  const double floor = floor_share * total / 15;
  total += floor * 15;
  const double room = kSymbolOne - 15;
  double below = 0;
  for (int j = 0; j < 15; ++j) {
    const double share = total > 0 ? below / total : j / 15.0;
    model.cond[static_cast<std::size_t>(j)] =
        static_cast<std::uint16_t>(j + std::lround(std::clamp(share, 0.0, 1.0) * room));
    below += std::max(nonzero[static_cast<std::size_t>(j)], 0.0) + floor;
  }
  model.cond[15] = static_cast<std::uint16_t>(kSymbolOne);
  model.count = std::min(count, kSymbolMaturedCount);
  return model;
}

BitModel bit_model_from(double zero, double one, double floor_share, std::uint16_t count) {
  BitModel model;
  const double total = zero + one;
  const double p = total > 0 ? (zero + floor_share * total / 2) / (total * (1 + floor_share)) : 0.5;
  model.p0 =
      static_cast<std::uint16_t>(std::lround(std::clamp(p * kProbOne, 64.0, kProbOne - 64.0)));
  model.count = std::min(count, kMaturedCount);
  return model;
}

SymbolModel symbol_model_from(const std::array<double, kSymbolCount>& weight, double floor_share,
                              std::uint16_t count) {
  SymbolModel model;
  double total = 0;
  for (double w : weight) total += std::max(w, 0.0);
  const double floor = floor_share * total / kSymbolCount;
  total += floor * kSymbolCount;
  // Every symbol keeps at least 1/32768: cdf[s] = s + the share of the rest below s.
  const double room = kSymbolOne - kSymbolCount;
  double below = 0;
  for (int s = 0; s < kSymbolCount; ++s) {
    const double share = total > 0 ? below / total : static_cast<double>(s) / kSymbolCount;
    model.cdf[static_cast<std::size_t>(s)] =
        static_cast<std::uint16_t>(s + std::lround(std::clamp(share, 0.0, 1.0) * room));
    below += std::max(weight[static_cast<std::size_t>(s)], 0.0) + floor;
  }
  model.cdf[kSymbolCount] = static_cast<std::uint16_t>(kSymbolOne);
  model.count = std::min(count, kSymbolMaturedCount);
  return model;
}

}  // namespace fapx::codec

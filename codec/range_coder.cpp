#include "codec/range_coder.h"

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

std::array<std::uint16_t, 256> make_mantissa_log_table() {
  std::array<std::uint16_t, 256> t{};
  for (int i = 0; i < 256; ++i)
    t[static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>(std::lround(std::log2(1.0 + i / 256.0) * 256.0));
  return t;
}

void CarryWriter::shift_low(std::uint64_t& low) {
  if (static_cast<std::uint32_t>(low) < 0xFF000000u || (low >> 32) != 0) {
    const auto carry = static_cast<std::uint8_t>(low >> 32);
    std::uint8_t pending = cache_;
    do {
      const auto byte = static_cast<std::uint8_t>(pending + carry);
      if (!first_byte_) out_->push_back(byte);
      first_byte_ = false;
      pending = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<std::uint8_t>(low >> 24);
  }
  ++cache_size_;
  low = (low & 0x00FFFFFFu) << 8;
}

void CarryWriter::finish(std::uint64_t low, std::uint32_t range) {
  // Pick the value in [low, low + range) with the most trailing zero bits.
  for (int k = 32; k >= 0; --k) {
    const std::uint64_t unit = std::uint64_t{1} << k;
    const std::uint64_t value = (low + unit - 1) & ~(unit - 1);
    if (value >= low && value < low + range) {
      low = value;
      break;
    }
  }
  for (int i = 0; i < 5; ++i) shift_low(low);
  // Trailing zeros are implied: the decoder reads zeros past the end.
  while (out_->size() > start_size_ && out_->back() == 0) out_->pop_back();
}

}  // namespace fapx::codec

// lane_coder_bench: how fast could residual integers decode under another entropy layer?
// A measurement for a future bitstream version (spec/bitstream.md 5.4), not part of the
// format. On the same synthetic packets of residual integers (68 per frame, 25 frames per
// packet, contexts as in spec 6.3) it compares the 2.0 integer coder (codec/int_coder.h
// over the binary range coder) with a candidate made for a decoder without
// data-dependent branches:
// - every integer is one path through a depth-5 binary tree of adaptive models (the 2.0
//   update rule): the first bin says zero or not, a nonzero magnitude is then one of 16
//   tokens (4 bins), a zero passes 4 certain bins (an identity step); the sign and the
//   token's low mantissa bits are raw, in a bit stream of their own;
// - the bins go to `Lanes` binary rANS coders (32-bit states, 16-bit words) sharing one
//   word stream: integer j of a frame goes to lane j mod Lanes, and the lanes advance
//   together one tree depth at a time, so their chains overlap (in scalar code, or one
//   lane per element of an AVX2 or AVX-512 register);
// - in a round (Lanes consecutive integers) every lane reads a node before any lane
//   updates it, so lanes sharing a model do not wait for each other.
// Prints bits per integer (packet overheads included) and decode ns per integer.
#include <time.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string_view>
#include <type_traits>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "codec/int_coder.h"
#include "codec/range_coder.h"

namespace {

constexpr int kIntsPerFrame = 68;
constexpr int kFramesPerPacket = 25;
constexpr int kIntsPerPacket = kIntsPerFrame * kFramesPerPacket;
constexpr int kSlots = 10;
constexpr int kContexts = kSlots * 3;  // (slot, c) as residual[slot][mode][c] at one mode

double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Packet {
  std::vector<std::int32_t> values;  // kIntsPerPacket, frame by frame
};

// Residual-like integers: each FAP draws from a two-sided geometric law of its own scale,
// with probability `zero_share` of an exact zero on top (keyframe tracks are mostly zero).
std::vector<Packet> make_packets(int packets, double mean_magnitude, double zero_share,
                                 unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::array<double, kIntsPerFrame> scale{};
  for (auto& s : scale) s = mean_magnitude * (0.5 + unit(rng));
  std::vector<Packet> out(static_cast<std::size_t>(packets));
  for (auto& packet : out) {
    packet.values.resize(kIntsPerPacket);
    for (int i = 0; i < kIntsPerPacket; ++i) {
      const double s = scale[static_cast<std::size_t>(i % kIntsPerFrame)];
      std::int32_t v = 0;
      if (unit(rng) >= zero_share) {
        v = static_cast<std::int32_t>(std::floor(-std::log(1.0 - unit(rng)) * s));
        if (unit(rng) < 0.5) v = -v;
      }
      packet.values[static_cast<std::size_t>(i)] = v;
    }
  }
  return out;
}

// Context of integer i of a frame given the previous values of its FAP (spec 6.3).
inline int context_of(int i, const std::array<std::int32_t, kIntsPerFrame>& last) {
  const std::int32_t m = std::abs(last[static_cast<std::size_t>(i)]);
  return (i % kSlots) * 3 + std::min(m, 2);
}

// ---------------------------------------------------------------- 2.0: int(m), range coder

std::vector<std::vector<std::uint8_t>> encode_2_0(const std::vector<Packet>& packets) {
  std::vector<std::vector<std::uint8_t>> out;
  for (const auto& packet : packets) {
    std::vector<std::uint8_t> bytes;
    fapx::codec::RangeEncoder rc(bytes);
    std::vector<fapx::codec::IntModel> models(kContexts);
    std::array<std::int32_t, kIntsPerFrame> last{};
    last.fill(1);
    for (int i = 0; i < kIntsPerPacket; ++i) {
      const int f = i % kIntsPerFrame;
      const std::int32_t v = packet.values[static_cast<std::size_t>(i)];
      fapx::codec::encode_int(rc, models[static_cast<std::size_t>(context_of(f, last))], v);
      last[static_cast<std::size_t>(f)] = v;
    }
    rc.finish();
    out.push_back(std::move(bytes));
  }
  return out;
}

std::int64_t decode_2_0(const std::vector<std::vector<std::uint8_t>>& streams,
                        std::vector<std::int32_t>& sink) {
  std::int64_t sum = 0;
  std::vector<fapx::codec::IntModel> models(kContexts);
  for (const auto& bytes : streams) {
    fapx::codec::RangeDecoder rc(bytes.data(), bytes.data() + bytes.size());
    std::fill(models.begin(), models.end(), fapx::codec::IntModel{});
    std::array<std::int32_t, kIntsPerFrame> last{};
    last.fill(1);
    for (int i = 0; i < kIntsPerPacket; ++i) {
      const int f = i % kIntsPerFrame;
      const auto v = static_cast<std::int32_t>(
          fapx::codec::decode_int(rc, models[static_cast<std::size_t>(context_of(f, last))]));
      last[static_cast<std::size_t>(f)] = v;
      sink[static_cast<std::size_t>(i)] = v;
      sum += v;
    }
  }
  return sum;
}

// ---------------------------------------------------------------- the lane candidate

// The tree has depth 5: its first bin says zero or not; a zero then passes four certain
// bins (probability 1: the rANS step is the identity, no bits, no branch), a nonzero
// magnitude is one of 16 tokens: 1..3 exact, then classes of two tokens each (the
// class's top mantissa bit), 15 escaping to an Elias-gamma code of the excess over 255.
constexpr int kDepth = 5;
constexpr int kNodes = 1 << kDepth;
constexpr std::array<std::uint32_t, 16> kTokenBase = {1,  2,  3,  4,  6,  8,   12,  16,
                                                      24, 32, 48, 64, 96, 128, 192, 256};
constexpr std::array<std::uint8_t, 16> kTokenExtra = {0, 0, 0, 1, 1, 2, 2, 3,
                                                      3, 4, 4, 5, 5, 6, 6, 0};
constexpr std::uint32_t kCertain = 65536;  // p0 of a bin that is always 0

// The tree path of a magnitude, most significant bin first.
inline unsigned path_of(std::uint32_t magnitude) {
  if (magnitude == 0) return 0;
  unsigned t = 0;
  while (t < 15 && kTokenBase[t + 1] <= magnitude) ++t;
  return 16 | t;
}

// 2.0's binary model (spec 5.1), with p0 wide enough to hold a certain bin.
struct LaneModel {
  std::uint32_t p0 = 32768;
  std::uint32_t count = 0;
  void update(unsigned bit) {
    const int shift = fapx::codec::kAdaptShift[count];
    count += count < fapx::codec::kMaturedCount;
    const std::uint32_t down = p0 - (p0 >> shift);
    const std::uint32_t up = p0 + ((65536u - p0) >> shift);
    p0 = bit ? down : up;  // a certain bin stays certain: it only ever codes 0
  }
};

struct TreeModel {
  std::array<LaneModel, kNodes> node;  // 1..31
  TreeModel() {
    for (unsigned n = 2; n < kNodes; n <<= 1) node[n].p0 = kCertain;  // below a zero
  }
};

class RawBitWriter {
 public:
  void put(std::uint64_t value, int bits) {
    for (int b = bits - 1; b >= 0; --b) {
      acc_ = (acc_ << 1) | ((value >> b) & 1);
      if (++used_ == 8) {
        bytes_.push_back(static_cast<std::uint8_t>(acc_));
        acc_ = 0;
        used_ = 0;
      }
    }
  }
  std::vector<std::uint8_t> finish() {
    if (used_ > 0) bytes_.push_back(static_cast<std::uint8_t>(acc_ << (8 - used_)));
    bytes_.resize(bytes_.size() + 8, 0);  // the reader loads 8 bytes at a time
    return std::move(bytes_);
  }

 private:
  std::vector<std::uint8_t> bytes_;
  std::uint32_t acc_ = 0;
  int used_ = 0;
};

// Reads most significant bit first, without a branch: bits(n) for 0 <= n <= 32.
class RawBitReader {
 public:
  explicit RawBitReader(const std::uint8_t* p) : p_(p) {}
  std::uint32_t bits(unsigned n) {
    std::uint64_t word = 0;
    std::memcpy(&word, p_ + (pos_ >> 3), 8);
    const std::uint64_t aligned = __builtin_bswap64(word) << (pos_ & 7);
    pos_ += n;
    return static_cast<std::uint32_t>((aligned >> 1) >> (63 - n));
  }

 private:
  const std::uint8_t* p_;
  unsigned pos_ = 0;
};

struct LanePacket {
  std::vector<std::uint32_t> initial_states;  // one per lane
  std::vector<std::uint16_t> words;           // in decoding order, then padding
  std::size_t word_count = 0;
  std::vector<std::uint8_t> raw;
  std::size_t bytes() const {
    return 4 * initial_states.size() + 2 * word_count + raw.size() - 8;  // minus padding
  }
};

constexpr std::uint32_t kLow = 1u << 16;  // rANS state interval [2^16, 2^32)

// One bin as the encoder records it for the backwards pass.
struct Bin {
  std::uint16_t p0;
  std::uint8_t lane;
  std::uint8_t bit;
};

// LastWins: lanes of a round that share a node all update it from its state before the
// round, the highest lane's result is kept (what a vector scatter does); else updates
// apply one after the other in lane order.
template <int Lanes, bool LastWins>
LanePacket encode_lanes(const Packet& packet) {
  std::vector<TreeModel> models(kContexts);
  std::vector<Bin> bins;
  RawBitWriter raw;
  std::array<std::int32_t, kIntsPerFrame> last{};
  last.fill(1);
  for (int frame = 0; frame < kFramesPerPacket; ++frame) {
    const std::int32_t* v = packet.values.data() + frame * kIntsPerFrame;
    for (int first = 0; first < kIntsPerFrame; first += Lanes) {
      const int count = std::min(Lanes, kIntsPerFrame - first);
      std::array<TreeModel*, Lanes> model{};
      std::array<unsigned, Lanes> path{};
      for (int j = 0; j < count; ++j) {
        model[static_cast<std::size_t>(j)] =
            &models[static_cast<std::size_t>(context_of(first + j, last))];
        path[static_cast<std::size_t>(j)] =
            path_of(static_cast<std::uint32_t>(std::abs(v[first + j])));
      }
      for (int depth = 0; depth < kDepth; ++depth) {
        std::array<unsigned, Lanes> node{};
        std::array<unsigned, Lanes> bit{};
        for (int j = 0; j < count; ++j) {
          const unsigned full = path[static_cast<std::size_t>(j)] | kNodes;
          node[static_cast<std::size_t>(j)] = full >> (kDepth - depth);
          bit[static_cast<std::size_t>(j)] = (full >> (kDepth - 1 - depth)) & 1;
          const std::uint32_t p0 = model[static_cast<std::size_t>(j)]->node[node[j]].p0;
          if (p0 != kCertain)  // a certain bin is not coded
            bins.push_back({static_cast<std::uint16_t>(p0), static_cast<std::uint8_t>(j),
                            static_cast<std::uint8_t>(bit[j])});
        }
        if constexpr (LastWins) {
          std::array<LaneModel, Lanes> updated{};
          for (int j = 0; j < count; ++j) {
            updated[static_cast<std::size_t>(j)] =
                model[static_cast<std::size_t>(j)]->node[node[j]];
            updated[static_cast<std::size_t>(j)].update(bit[static_cast<std::size_t>(j)]);
          }
          for (int j = 0; j < count; ++j)
            model[static_cast<std::size_t>(j)]->node[node[j]] =
                updated[static_cast<std::size_t>(j)];
        } else {
          for (int j = 0; j < count; ++j)
            model[static_cast<std::size_t>(j)]->node[node[j]].update(
                bit[static_cast<std::size_t>(j)]);
        }
      }
      for (int j = 0; j < count; ++j) {
        const std::int32_t value = v[first + j];
        const auto magnitude = static_cast<std::uint32_t>(std::abs(value));
        last[static_cast<std::size_t>(first + j)] = value;
        if (magnitude == 0) continue;
        const unsigned t = path[static_cast<std::size_t>(j)] & 15;
        raw.put(value < 0, 1);
        if (t == 15) {
          const std::uint32_t excess = magnitude - 255;  // >= 1
          const int width = 32 - std::countl_zero(excess);
          raw.put(0, width - 1);
          raw.put(excess, width);
        } else if (kTokenExtra[t] > 0) {
          raw.put(magnitude - kTokenBase[t], kTokenExtra[t]);
        }
      }
    }
  }
  // rANS runs backwards: the last bin is encoded first.
  LanePacket out;
  std::array<std::uint32_t, Lanes> state{};
  state.fill(kLow);
  std::vector<std::uint16_t> reversed;
  for (auto it = bins.rbegin(); it != bins.rend(); ++it) {
    std::uint32_t& x = state[it->lane];
    const std::uint32_t freq = it->bit ? 65536u - it->p0 : it->p0;
    const std::uint32_t start = it->bit ? it->p0 : 0u;
    if (x >= (freq << 16)) {  // ((kLow >> 16) << 16) x freq
      reversed.push_back(static_cast<std::uint16_t>(x));
      x >>= 16;
    }
    x = ((x / freq) << 16) + (x % freq) + start;
  }
  out.initial_states.assign(state.begin(), state.end());
  out.words.assign(reversed.rbegin(), reversed.rend());
  out.word_count = out.words.size();
  out.words.resize(out.words.size() + 16, 0);  // vector decoders load 16 words at a time
  out.raw = raw.finish();
  return out;
}

// Raw bits after path p (kNodes + p is the leaf): the sign and the token's mantissa bits.
constexpr std::array<std::uint8_t, kNodes> kRawBits = [] {
  std::array<std::uint8_t, kNodes> bits{};
  for (std::size_t t = 0; t < 16; ++t) bits[16 + t] = static_cast<std::uint8_t>(1 + kTokenExtra[t]);
  return bits;
}();
// Magnitude of path p before its mantissa bits, and their count.
constexpr std::array<std::uint32_t, kNodes> kPathBase = [] {
  std::array<std::uint32_t, kNodes> base{};
  for (std::size_t t = 0; t < 16; ++t) base[16 + t] = kTokenBase[t];
  return base;
}();
constexpr std::array<std::uint8_t, kNodes> kPathExtra = [] {
  std::array<std::uint8_t, kNodes> extra{};
  for (std::size_t t = 0; t < 16; ++t) extra[16 + t] = kTokenExtra[t];
  return extra;
}();

// The value of the integer whose tree path (the leaf minus kNodes) is `path`: its raw
// sign and mantissa bits, and the Elias-gamma excess of the escape token.
inline std::int32_t read_value(unsigned path, RawBitReader& raw) {
  std::uint32_t magnitude = kPathBase[path];
  const std::uint32_t bits = raw.bits(kRawBits[path]);
  const unsigned extra = kPathExtra[path];
  if (path == 31) [[unlikely]] {
    int zeros = 0;
    while (raw.bits(1) == 0) ++zeros;
    magnitude = 255 + ((1u << zeros) | raw.bits(static_cast<unsigned>(zeros)));
  }
  magnitude += bits & ((1u << extra) - 1);
  const std::uint32_t negative = 0 - ((bits >> extra) & 1);
  return static_cast<std::int32_t>((magnitude ^ negative) - negative);
}

template <int Lanes>
std::int64_t decode_lanes(const std::vector<LanePacket>& packets, std::vector<std::int32_t>& sink) {
  std::int64_t sum = 0;
  std::vector<TreeModel> models(kContexts);
  for (const auto& packet : packets) {
    std::fill(models.begin(), models.end(), TreeModel{});
    std::array<std::uint32_t, Lanes> x{};
    for (int j = 0; j < Lanes; ++j)
      x[static_cast<std::size_t>(j)] = packet.initial_states[static_cast<std::size_t>(j)];
    const std::uint16_t* word = packet.words.data();
    RawBitReader raw(packet.raw.data());
    std::array<std::int32_t, kIntsPerFrame> last{};
    last.fill(1);
    std::int32_t* out = sink.data();
    // One round: `count` lanes (Lanes but for a frame's last round), all at depth d
    // before any at depth d + 1.
    const auto round = [&](int first, auto count_constant) {
      constexpr int count = decltype(count_constant)::value;
      std::array<LaneModel*, count> tree{};
      std::array<unsigned, count> node{};
      for (int j = 0; j < count; ++j) {
        tree[j] = models[static_cast<std::size_t>(context_of(first + j, last))].node.data();
        node[j] = 1;
      }
      for (int depth = 0; depth < kDepth; ++depth) {
        std::array<std::uint32_t, count> p{};
        std::array<unsigned, count> bit{};
        for (int j = 0; j < count; ++j) p[j] = tree[j][node[j]].p0;
        for (int j = 0; j < count; ++j) {
          const std::uint32_t slot = x[j] & 0xFFFF;
          const unsigned b = slot >= p[j];
          const std::uint32_t freq = b ? 65536u - p[j] : p[j];
          const std::uint32_t start = b ? p[j] : 0u;
          std::uint32_t next = freq * (x[j] >> 16) + slot - start;
          const bool refill = next < kLow;
          next = refill ? (next << 16) | *word : next;
          word += refill;
          x[j] = next;
          bit[j] = b;
        }
        for (int j = 0; j < count; ++j) {
          tree[j][node[j]].update(bit[j]);
          node[j] = 2 * node[j] + bit[j];
        }
      }
      for (int j = 0; j < count; ++j) {
        const std::int32_t value = read_value(node[j] - kNodes, raw);
        last[static_cast<std::size_t>(first + j)] = value;
        *out++ = value;
        sum += value;
      }
    };
    constexpr int kFullRounds = kIntsPerFrame / Lanes;
    constexpr int kTail = kIntsPerFrame % Lanes;
    for (int frame = 0; frame < kFramesPerPacket; ++frame) {
      for (int r = 0; r < kFullRounds; ++r) round(r * Lanes, std::integral_constant<int, Lanes>{});
      if constexpr (kTail > 0) round(kFullRounds * Lanes, std::integral_constant<int, kTail>{});
    }
    if (out != sink.data() + kIntsPerPacket) std::abort();
  }
  return sum;
}

#if defined(__x86_64__)
// Eight lanes in one AVX2 register each step: models packed as p0 | count << 20 in one
// 32-bit word per node (gathered, then written back lane by lane: the highest lane wins).
struct PackedTrees {
  // kContexts trees, then one of only certain bins for the lanes a frame's last round
  // leaves idle (they decode nothing and never refill).
  std::vector<std::uint32_t> node;
  void reset() {
    node.assign((kContexts + 1) * kNodes, 32768u);
    for (int c = 0; c <= kContexts; ++c)
      for (unsigned n = 2; n < kNodes; n <<= 1)
        node[static_cast<std::size_t>(c * kNodes) + n] = kCertain;
    for (unsigned n = 0; n < kNodes; ++n) node[kContexts * kNodes + n] = kCertain;
  }
};

// For a refill mask m (bit j: lane j reads a word): lane j takes word (number of refilling
// lanes below j).
constexpr std::array<std::array<std::uint32_t, 8>, 256> kRefillPermute = [] {
  std::array<std::array<std::uint32_t, 8>, 256> table{};
  for (unsigned m = 0; m < 256; ++m) {
    unsigned k = 0;
    for (unsigned j = 0; j < 8; ++j) {
      table[m][j] = k;
      k += (m >> j) & 1;
    }
  }
  return table;
}();

__attribute__((target("avx2,bmi2,popcnt"))) std::int64_t decode_lanes_avx2(
    const std::vector<LanePacket>& packets, std::vector<std::int32_t>& sink) {
  std::int64_t sum = 0;
  PackedTrees trees;
  const __m256i low16 = _mm256_set1_epi32(0xFFFF);
  const __m256i p_mask = _mm256_set1_epi32(0x1FFFF);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i prob_one = _mm256_set1_epi32(65536);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i matured = _mm256_set1_epi32(fapx::codec::kMaturedCount);
  for (const auto& packet : packets) {
    trees.reset();
    std::uint32_t* node_base = trees.node.data();
    __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(packet.initial_states.data()));
    const std::uint16_t* word = packet.words.data();
    RawBitReader raw(packet.raw.data());
    std::array<std::int32_t, kIntsPerFrame> last{};
    last.fill(1);
    std::int32_t* out = sink.data();
    // Rounds of 8 integers; a frame's last round leaves lanes idle.
    for (int frame = 0; frame < kFramesPerPacket; ++frame) {
      for (int first = 0; first < kIntsPerFrame; first += 8) {
        const int count = std::min(8, kIntsPerFrame - first);
        alignas(32) std::array<std::int32_t, 8> base{};
        for (int j = 0; j < 8; ++j)
          base[static_cast<std::size_t>(j)] =
              (j < count ? context_of(first + j, last) : kContexts) * kNodes;
        const __m256i tree = _mm256_load_si256(reinterpret_cast<const __m256i*>(base.data()));
        __m256i n = one;
        for (int depth = 0; depth < kDepth; ++depth) {
          const __m256i index = _mm256_add_epi32(tree, n);
          const __m256i m =
              _mm256_i32gather_epi32(reinterpret_cast<const int*>(node_base), index, 4);
          const __m256i p = _mm256_and_si256(m, p_mask);
          const __m256i count_v = _mm256_srli_epi32(m, 20);
          const __m256i slot = _mm256_and_si256(x, low16);
          const __m256i bit = _mm256_cmpgt_epi32(slot, _mm256_sub_epi32(p, one));  // slot >= p
          const __m256i freq = _mm256_blendv_epi8(p, _mm256_sub_epi32(prob_one, p), bit);
          const __m256i start = _mm256_and_si256(bit, p);
          __m256i next = _mm256_sub_epi32(
              _mm256_add_epi32(_mm256_mullo_epi32(freq, _mm256_srli_epi32(x, 16)), slot), start);
          const __m256i refill = _mm256_cmpeq_epi32(_mm256_srli_epi32(next, 16), zero);
          const unsigned mask =
              static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(refill)));
          const __m256i words =
              _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(word)));
          const __m256i lane_words = _mm256_permutevar8x32_epi32(
              words,
              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kRefillPermute[mask].data())));
          next = _mm256_blendv_epi8(next, _mm256_or_si256(_mm256_slli_epi32(next, 16), lane_words),
                                    refill);
          word += std::popcount(mask);
          x = next;
          // The update (spec 5.1): shift 1 + (count >= 1) + (count >= 3) + (count >= 6).
          const __m256i shift = _mm256_sub_epi32(
              _mm256_sub_epi32(_mm256_sub_epi32(one, _mm256_cmpgt_epi32(count_v, zero)),
                               _mm256_cmpgt_epi32(count_v, _mm256_set1_epi32(2))),
              _mm256_cmpgt_epi32(count_v, _mm256_set1_epi32(5)));
          const __m256i up =
              _mm256_add_epi32(p, _mm256_srlv_epi32(_mm256_sub_epi32(prob_one, p), shift));
          const __m256i down = _mm256_sub_epi32(p, _mm256_srlv_epi32(p, shift));
          const __m256i new_count = _mm256_sub_epi32(count_v, _mm256_cmpgt_epi32(matured, count_v));
          const __m256i updated =
              _mm256_or_si256(_mm256_blendv_epi8(up, down, bit), _mm256_slli_epi32(new_count, 20));
          alignas(32) std::array<std::uint32_t, 8> lane_index{}, lane_value{};
          _mm256_store_si256(reinterpret_cast<__m256i*>(lane_index.data()), index);
          _mm256_store_si256(reinterpret_cast<__m256i*>(lane_value.data()), updated);
          for (int j = 0; j < 8; ++j)
            node_base[lane_index[static_cast<std::size_t>(j)]] =
                lane_value[static_cast<std::size_t>(j)];
          n = _mm256_sub_epi32(_mm256_add_epi32(n, n), bit);
        }
        alignas(32) std::array<std::uint32_t, 8> leaf{};
        _mm256_store_si256(reinterpret_cast<__m256i*>(leaf.data()), n);
        for (int j = 0; j < count; ++j) {
          const std::int32_t value = read_value(leaf[static_cast<std::size_t>(j)] - kNodes, raw);
          last[static_cast<std::size_t>(first + j)] = value;
          *out++ = value;
          sum += value;
        }
      }
    }
    if (out != sink.data() + kIntsPerPacket) std::abort();
  }
  return sum;
}

// GCC 12's AVX-512 headers start some intrinsics from _mm512_undefined_epi32(), which its
// own -Wmaybe-uninitialized then reports (a false positive; as in player/raster).
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// Sixteen lanes in one AVX-512 register: the expand instruction places the refill words,
// a scatter writes the models back (overlapping lanes: the highest wins, as LastWins).
__attribute__((target("avx512f,avx512bw,avx512vl,bmi2,popcnt"))) std::int64_t decode_lanes_avx512(
    const std::vector<LanePacket>& packets, std::vector<std::int32_t>& sink) {
  std::int64_t sum = 0;
  PackedTrees trees;
  const __m512i low16 = _mm512_set1_epi32(0xFFFF);
  const __m512i p_mask = _mm512_set1_epi32(0x1FFFF);
  const __m512i one = _mm512_set1_epi32(1);
  const __m512i prob_one = _mm512_set1_epi32(65536);
  const __m512i state_low = _mm512_set1_epi32(static_cast<int>(kLow));
  const __m512i matured = _mm512_set1_epi32(fapx::codec::kMaturedCount);
  for (const auto& packet : packets) {
    trees.reset();
    int* node_base = reinterpret_cast<int*>(trees.node.data());
    __m512i x = _mm512_loadu_si512(packet.initial_states.data());
    const std::uint16_t* word = packet.words.data();
    RawBitReader raw(packet.raw.data());
    std::array<std::int32_t, kIntsPerFrame> last{};
    last.fill(1);
    std::int32_t* out = sink.data();
    for (int frame = 0; frame < kFramesPerPacket; ++frame) {
      for (int first = 0; first < kIntsPerFrame; first += 16) {
        const int count = std::min(16, kIntsPerFrame - first);
        alignas(64) std::array<std::int32_t, 16> base{};
        for (int j = 0; j < 16; ++j)
          base[static_cast<std::size_t>(j)] =
              (j < count ? context_of(first + j, last) : kContexts) * kNodes;
        const __m512i tree = _mm512_load_si512(base.data());
        __m512i n = one;
        for (int depth = 0; depth < kDepth; ++depth) {
          const __m512i index = _mm512_add_epi32(tree, n);
          const __m512i m = _mm512_i32gather_epi32(index, node_base, 4);
          const __m512i p = _mm512_and_si512(m, p_mask);
          const __m512i count_v = _mm512_srli_epi32(m, 20);
          const __m512i slot = _mm512_and_si512(x, low16);
          const __mmask16 bit = _mm512_cmpge_epu32_mask(slot, p);
          const __m512i freq = _mm512_mask_sub_epi32(p, bit, prob_one, p);
          const __m512i start = _mm512_maskz_mov_epi32(bit, p);
          __m512i next = _mm512_sub_epi32(
              _mm512_add_epi32(_mm512_mullo_epi32(freq, _mm512_srli_epi32(x, 16)), slot), start);
          const __mmask16 refill = _mm512_cmplt_epu32_mask(next, state_low);
          const __m512i words =
              _mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(word)));
          next = _mm512_mask_or_epi32(next, refill, _mm512_slli_epi32(next, 16),
                                      _mm512_maskz_expand_epi32(refill, words));
          word += std::popcount(static_cast<unsigned>(refill));
          x = next;
          __m512i shift = one;
          shift = _mm512_mask_add_epi32(shift, _mm512_cmpge_epu32_mask(count_v, one), shift, one);
          shift = _mm512_mask_add_epi32(
              shift, _mm512_cmpge_epu32_mask(count_v, _mm512_set1_epi32(3)), shift, one);
          shift = _mm512_mask_add_epi32(
              shift, _mm512_cmpge_epu32_mask(count_v, _mm512_set1_epi32(6)), shift, one);
          const __m512i up =
              _mm512_add_epi32(p, _mm512_srlv_epi32(_mm512_sub_epi32(prob_one, p), shift));
          const __m512i down = _mm512_sub_epi32(p, _mm512_srlv_epi32(p, shift));
          const __m512i new_count = _mm512_min_epu32(_mm512_add_epi32(count_v, one), matured);
          const __m512i updated = _mm512_or_si512(_mm512_mask_blend_epi32(bit, up, down),
                                                  _mm512_slli_epi32(new_count, 20));
          _mm512_i32scatter_epi32(node_base, index, updated, 4);
          const __m512i doubled = _mm512_add_epi32(n, n);
          n = _mm512_mask_add_epi32(doubled, bit, doubled, one);
        }
        alignas(64) std::array<std::uint32_t, 16> leaf{};
        _mm512_store_si512(leaf.data(), n);
        for (int j = 0; j < count; ++j) {
          const std::int32_t value = read_value(leaf[static_cast<std::size_t>(j)] - kNodes, raw);
          last[static_cast<std::size_t>(first + j)] = value;
          *out++ = value;
          sum += value;
        }
      }
    }
    if (out != sink.data() + kIntsPerPacket) std::abort();
  }
  return sum;
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

template <typename Decode>
double ns_per_int(Decode decode, std::size_t ints, int repeats) {
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = thread_seconds();
    decode();
    best = std::min(best, thread_seconds() - t0);
  }
  return 1e9 * best / static_cast<double>(ints);
}

template <int Lanes, bool Avx2 = false>
void report_lanes(const std::vector<Packet>& packets, int repeats, double bits_2_0) {
  std::vector<LanePacket> encoded;
  std::size_t bytes = 0;
  for (const auto& packet : packets) {
    encoded.push_back(encode_lanes<Lanes, Avx2>(packet));
    bytes += encoded.back().bytes();
  }
  std::vector<std::int32_t> sink(kIntsPerPacket);
  // Round trip of the first packet, then the timing over all.
  const auto decode = [&](const std::vector<LanePacket>& some) {
#if defined(__x86_64__)
    if constexpr (Avx2 && Lanes == 16) return decode_lanes_avx512(some, sink);
    if constexpr (Avx2 && Lanes == 8) return decode_lanes_avx2(some, sink);
#endif
    return decode_lanes<Lanes>(some, sink);
  };
  decode({encoded.front()});
  if (!std::equal(sink.begin(), sink.end(), packets.front().values.begin())) {
    std::printf("lanes %d%s: ROUND TRIP FAILED\n", Lanes, Avx2 ? " vector" : "");
    std::exit(1);
  }
  volatile std::int64_t keep = 0;
  const std::size_t ints = packets.size() * kIntsPerPacket;
  const double ns = ns_per_int([&] { keep = keep + decode(encoded); }, ints, repeats);
  const double bits = 8.0 * static_cast<double>(bytes) / static_cast<double>(ints);
  std::printf("  tree tokens, %d rANS lane%s%s: %.3f bits/int (%+.1f%%), %5.2f ns/int\n", Lanes,
              Lanes > 1 ? "s" : " ",
              !Avx2         ? "       "
              : Lanes == 16 ? " AVX-512"
                            : " AVX2   ",
              bits, 100.0 * (bits / bits_2_0 - 1.0), ns);
}

void run(const char* name, double mean_magnitude, double zero_share, int packets, int repeats) {
  const std::vector<Packet> data = make_packets(packets, mean_magnitude, zero_share, 7);
  const std::size_t ints = data.size() * kIntsPerPacket;
  const auto streams = encode_2_0(data);
  std::size_t bytes = 0;
  for (const auto& s : streams) bytes += s.size();
  std::vector<std::int32_t> sink(kIntsPerPacket);
  volatile std::int64_t keep = 0;
  const double ns = ns_per_int([&] { keep = keep + decode_2_0(streams, sink); }, ints, repeats);
  const double bits = 8.0 * static_cast<double>(bytes) / static_cast<double>(ints);
  std::printf("%s (mean |v| %.1f, %.0f%% extra zeros), %zu integers:\n", name, mean_magnitude,
              100 * zero_share, ints);
  std::printf("  2.0 int(m), range coder:   %.3f bits/int          %5.2f ns/int\n", bits, ns);
  report_lanes<1>(data, repeats, bits);
  report_lanes<2>(data, repeats, bits);
  report_lanes<4>(data, repeats, bits);
  report_lanes<8>(data, repeats, bits);
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) report_lanes<8, true>(data, repeats, bits);
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw"))
    report_lanes<16, true>(data, repeats, bits);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  int packets = 400;
  if (argc > 1) {
    char* end = nullptr;
    packets = static_cast<int>(std::strtol(argv[1], &end, 10));
    if (end == argv[1] || *end != '\0' || packets < 1) {
      std::fprintf(stderr, "usage: lane_coder_bench [PACKETS]  (positive count, default 400)\n");
      return 2;
    }
  }
  std::printf("lane_coder_bench: decode thread CPU time, fastest of 5; packets of %d x %d\n",
              kFramesPerPacket, kIntsPerFrame);
  run("noisy-like", 2.5, 0.0, packets, 5);
  run("keyframe-like", 1.0, 0.6, packets, 5);
  return 0;
}

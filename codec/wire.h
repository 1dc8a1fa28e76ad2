// Wire constants of the .fapx bitstream (spec/bitstream.md). Every value here is FROZEN for
// bitstream version 2: changing one breaks every stream written before. Add, never edit.
#pragma once

#include <array>
#include <cstdint>

namespace fapx::wire {

// Version rule (spec/bitstream.md, "Versions"): a decoder reads every stream whose
// version_major equals its own and whose version_minor is <= its own; a newer minor only
// appends header fields, which header_length lets an older decoder skip.
inline constexpr std::uint8_t kVersionMajor = 2;
inline constexpr std::uint8_t kVersionMinor = 0;
// Low-delay streams (continuation packets, packet_continue_sync) are labelled 2.1; every
// other stream stays 2.0, so a 2.0 decoder reads it. This decoder reads both.
inline constexpr std::uint8_t kVersionMinorLowDelay = 1;
// 2.2: a stream whose codebook is not embedded carries codebook_check, the codebook's whole
// 64-bit content hash, at the end of its stream header (spec/bitstream.md 3, 10).
inline constexpr std::uint8_t kVersionMinorCodebookCheck = 2;
// 2.3: region_quant, the quantiser of the FAPs of codebook regions when it is not fap_quant
// (a visually bounded patterns-only stream: coarse representatives and residuals, exact
// plain FAPs such as head rotation), after codebook_check (spec/bitstream.md 3, 10).
inline constexpr std::uint8_t kVersionMinorRegionQuant = 3;
// The newest minor version this decoder reads (and the encoder may write).
inline constexpr std::uint8_t kVersionMinorNewest = kVersionMinorRegionQuant;

// stream_header(): magic "FAPX".
inline constexpr std::array<std::uint8_t, 4> kStreamMagic = {0x46, 0x41, 0x50, 0x58};
// packet(): packet_sync. Not emulation-protected: the CRC-32 tells a false sync apart.
inline constexpr std::array<std::uint8_t, 2> kPacketSync = {0xFA, 0xC7};
// 2.1: a continuation packet, whose first frame is inter and which carries the models and
// prediction state of the packet before it (spec/bitstream.md 4.1).
inline constexpr std::array<std::uint8_t, 2> kPacketContinueSync = {0xFA, 0xC8};

// quant_mode
inline constexpr std::uint8_t kQuantModeFapQuant = 0;  // step = QP[fap] x fap_quant (0: 1)
inline constexpr std::uint8_t kQuantModeMaxError = 1;  // step = 2 x max_error for all FAPs

// header flags
inline constexpr std::uint8_t kFlagPatternsOnly = 1u << 0;
inline constexpr std::uint8_t kFlagCodebookEmbedded = 1u << 1;
inline constexpr std::uint8_t kKnownFlags = kFlagPatternsOnly | kFlagCodebookEmbedded;

// residual_mode
inline constexpr int kResidualNone = 0;      // level = pattern prediction
inline constexpr int kResidualSpatial = 1;   // level = pattern prediction + residual
inline constexpr int kResidualTemporal = 2;  // level = previous level + pattern motion + residual

// Limits a decoder enforces (a stream beyond them is damaged or hostile).
inline constexpr std::uint32_t kMaxFramesPerPacket = 65535;
inline constexpr std::uint32_t kMaxPacketLength = 1u << 26;
inline constexpr std::uint32_t kMaxHeaderLength = 1u << 26;
inline constexpr std::uint32_t kMaxRegions = 64;
inline constexpr std::uint32_t kMaxPatternsPerRegion = 256;
inline constexpr int kMaxIntClass = 46;               // |coded integer| < 2^47
inline constexpr std::int64_t kMaxLevel = 1LL << 40;  // |reconstructed level| limit
inline constexpr std::int64_t kMaxInputLevel = 1LL << 30;

// Entropy coder (range coder) constants.
inline constexpr int kProbBits = 16;
inline constexpr std::uint32_t kTopValue = 1u << 24;

}  // namespace fapx::wire

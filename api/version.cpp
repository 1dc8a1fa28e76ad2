#include "fapx/version.h"

#include <cstdio>
#include <vector>

#include "codec/wire.h"
#include "patterns/codebook.h"

namespace fapx::api {

const char* library_version() { return FAPX_LIBRARY_VERSION; }

Version bitstream_version() { return {wire::kVersionMajor, wire::kVersionMinorNewest}; }

std::uint64_t default_codebook_hash() { return fapx::codebook_hash(fapx::default_codebook()); }

std::string hex(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

}  // namespace fapx::api

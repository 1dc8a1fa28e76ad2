// fapx public API: versions. Everything under include/fapx/ is the installed interface;
// nothing here names a type of the library's internals. See docs/api.md.
#pragma once

#include <cstdint>
#include <string>

namespace fapx::api {

struct Version {
  int major = 0;
  int minor = 0;
};

// The library's version, "MAJOR.MINOR.PATCH".
const char* library_version();
// The newest .fapx bitstream version this library writes (each stream is labelled with the
// lowest version that holds what it uses: a default stream is 2.2, a visually bounded
// patterns-only one 2.3). It reads every stream of the same major version and a minor
// version up to this one.
Version bitstream_version();
// The hash that names the built-in codebook in streams (64-bit FNV-1a of its .fapp bytes).
std::uint64_t default_codebook_hash();
// A 64-bit hash as 16 lower-case hex digits, as the CLI and its JSON print it.
std::string hex(std::uint64_t value);

}  // namespace fapx::api

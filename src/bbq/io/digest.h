// FNV-1a, 64 bit: the one hash of the project's keys and digests (a batch case's key, a saved
// start's model digest, a randomised factor's stream). Not cryptographic: it tells honest
// inputs apart, fast and the same on every platform.
#pragma once

#include <cstdint>
#include <string_view>

namespace bbq {

inline constexpr std::uint64_t kFnv1aBasis = 14695981039346656037ull;  // offset basis
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ull;

// The hash of `bytes`, continuing from `h` (the basis: a fresh hash).
inline std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t h = kFnv1aBasis) {
  for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * kFnv1aPrime;
  return h;
}

}  // namespace bbq

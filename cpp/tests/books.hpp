// Codebooks for the factorizer's tests.
#pragma once

#include <cstdint>

#include "cmlarm/codebooks.hpp"

namespace cmlarm_tests {

/// Three random phasor codebooks of 19, 23 and 29 entries, d = 1024.
inline cmlarm::Codebooks<cmlarm::c64> random_books(std::uint64_t seed) {
  return cmlarm::Codebooks<cmlarm::c64>({cmlarm::random_phasors<cmlarm::c64>(1024, 19, seed), cmlarm::random_phasors<cmlarm::c64>(1024, 23, seed + 1),
                                        cmlarm::random_phasors<cmlarm::c64>(1024, 29, seed + 2)});
}

}  // namespace cmlarm_tests

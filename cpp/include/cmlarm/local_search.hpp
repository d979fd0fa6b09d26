// The local factorization: the configurations fewest state steps from a current one whose product
// clears a similarity threshold with p (the tracking tick's search; the paper's own criterion, Sec. IV.A:
// "minimize the total change across the arm angle states").
//
// The neighbourhood of radius r holds every configuration exactly r state steps from `current`, summed
// over the factors: on a ring of m states a step wraps around, on a linear graph it stops at the ends.
// Radii grow from 0 until one holds an accepted configuration (similarity >= threshold and admissible);
// every accepted configuration of that radius is returned, best similarity first.
//
// Scoring is the resonator's unbind-and-compare restricted to neighbouring entries: for a candidate that
// changes the factors S and keeps the others at `current`,
//
//   sim = | sum_i u_S,i prod_{k in S} b_k[c_k]_i | / (|p| |q|),   u_S = conj(p) (.) prod_{j not in S} b_j[current_j]
//
// so a candidate costs one product of length d per changed factor, and no configuration outside the
// neighbourhood is ever touched. The search ends early at `max_candidates` scored configurations or at
// the deadline; it then reports the best admissible configuration it scored.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "cmlarm/factorize.hpp"

namespace cmlarm {

struct LocalSearchConfig {
  double threshold = 0.99;  ///< acceptance threshold on the product's similarity with p
  Acceptance acceptance = Acceptance::Magnitude;
  /// At most this many configurations scored in all (radius 3 of a 12-factor neighbourhood holds 2,312).
  Index max_candidates = 4096;
  /// No radius beyond this (a neighbourhood of radius r around n factors holds O((2n)^r / r!) configurations).
  Index max_radius = 8;
  /// Wall-clock limit in seconds, checked before every group of candidates (inf: none).
  double deadline = std::numeric_limits<double>::infinity();
  /// Ask `accept` of a candidate before scoring it (for a cheap and selective `accept`: a controller's
  /// geometric check of a target few configurations can meet). The accepted configurations and the radius
  /// are the same as without; a candidate `accept` refuses still counts towards max_candidates, unscored,
  /// and `best` is then the best of the current configuration and the accepted ones.
  bool screen_first = false;
};

void check_config(const LocalSearchConfig& c);

/// A scored configuration.
struct Candidate {
  std::vector<Index> indices;
  double similarity = 0.0;
  Index steps = 0;  ///< state steps from current
};

struct LocalSearchResult {
  /// The accepted configurations at the smallest radius that has any, best similarity first (empty: none).
  std::vector<Candidate> accepted;
  Index radius = -1;          ///< that radius, or -1
  Index searched_radius = 0;  ///< the largest radius begun
  Index scored = 0;           ///< configurations scored
  /// The admissible configuration of highest similarity among those scored (empty indices: none was).
  Candidate best;
  bool timed_out = false;
  bool exhausted = false;     ///< stopped by max_candidates or max_radius without an accepted configuration
};

/// Searches the neighbourhood of `current` (one index per codebook; ring[k] tells whether factor k's
/// states wrap around). `admissible` (optional) is asked only of configurations that clear the threshold
/// or beat the best similarity seen; `accept` (optional) is a further condition for acceptance only (a
/// controller's geometric check), so the best seen need not meet it.
template <class T>
LocalSearchResult local_search(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                               const std::vector<Index>& current, const std::vector<bool>& ring,
                               const LocalSearchConfig& config = {}, const Admissible& admissible = {},
                               const Admissible& accept = {});

/// State steps between two configurations: sum over factors of |i - j|, or the shorter way round a ring.
Index state_steps(const std::vector<Index>& a, const std::vector<Index>& b, const std::vector<Index>& sizes,
                  const std::vector<bool>& ring);
/// The largest single-factor change between two configurations, measured as state_steps does.
Index largest_step(const std::vector<Index>& a, const std::vector<Index>& b, const std::vector<Index>& sizes,
                   const std::vector<bool>& ring);

}  // namespace cmlarm

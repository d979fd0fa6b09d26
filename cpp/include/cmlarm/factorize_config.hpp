// The factorizer's settings (FactorizeConfig) and the choices they name: the method, the update order,
// the acceptance measure and the resonator's projection. The defaults are the paper's values where it
// gives them; each setting's comment says what it does and why it has its default.
#pragma once

#include <cstdint>
#include <limits>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

/// Exhaustive: the best of all prod m_k configurations by one GEMM scan (exhaustive_search), for small
/// arms; refused above FactorizeConfig::exhaustive_limit.
enum class Method { Resonator, Hopfield, Exhaustive };
enum class Order { Sequential, Synchronous };
enum class Acceptance { Real, Magnitude };
/// The resonator's cleanup through a codebook B: Adjoint is B B^H u (Eq. 16 as printed); Pinv is
/// B B^+ u, the least-squares projection onto the span of B ("OLS weights"), which keeps a codebook
/// entry a fixed point even when the entries are strongly correlated, as FPE arm states are.
enum class Projection { Adjoint, Pinv };

/// Settings; the defaults are the paper's values where it gives them.
struct FactorizeConfig {
  Method method = Method::Resonator;
  /// Sequential: each factor sees the others' newest estimates (Gauss-Seidel). Synchronous: all
  /// factors update from the previous iteration's estimates (Jacobi), as Eq. 16 is printed.
  /// Sequential by default: synchronous never solved an arm target on its first initialization and
  /// needed 138 +- 77 initializations (with Pinv, Magnitude), sequential 5.4 +- 5.7.
  Order order = Order::Sequential;
  /// Pinv by default: on the paper's arm codebooks Adjoint (Eq. 16 as printed) solved only 61 % of
  /// targets within 0.1 after 223 +- 402 initializations; Pinv, 100 % after 5.4 +- 5.7 (cmlarm
  /// experiment factorize). Random uncorrelated codebooks are solved by both.
  Projection projection = Projection::Pinv;
  Index max_iterations = 50;      ///< per initialization
  /// Resonator: with readout_every_iteration, an initialization stops when its decoding has not changed
  /// for this many iterations; without, decoded indices are compared every this many iterations.
  Index check_every = 10;
  /// Decode every iteration and test each new decoding against the threshold at once (O(n d) for the
  /// product's similarity), instead of only at convergence (both methods).
  bool readout_every_iteration = true;
  /// Hopfield: softmax inverse temperature on cosine similarities. 160 with hopfield_converged 0.99
  /// (README: factorizer v2): with 40 and 0.75 an initialization stopped after 1-2 iterations, which
  /// reaches few arm targets of 8 or more segments.
  double beta = 160.0;
  /// Hopfield: beta anneals linearly from beta_start to beta over the first anneal_iterations of every
  /// initialization (0: beta throughout). 40 (the paper's beta) over 10 iterations: on the tuning targets
  /// the first round accepted 91 % against 87 % at a constant 160, in two thirds of the time (README).
  double beta_start = 40.0;
  Index anneal_iterations = 10;
  double hopfield_converged = 0.99;  ///< Hopfield: converged when every factor's best |sim| reaches it
  Index max_inits = 50;           ///< initializations per threshold
  double threshold = 0.99;        ///< acceptance threshold on sim(decoded product, p)
  double threshold_step = 0.01;   ///< drop after max_inits failures
  double threshold_floor = 0.5;   ///< lowest threshold tried; the search ends there
  /// Magnitude by default: on the arm codebooks it accepted on the first initialization 26 % of the
  /// time against 9 % for Real, for a mean displacement of 0.053 against 0.043 (cmlarm experiment factorize).
  Acceptance acceptance = Acceptance::Magnitude;
  /// Chance that a factor is re-drawn at a restart (>= 1 factor is). 1/4 helped Hopfield on ring12 from
  /// the superposition (99 % of tuning targets against 95 %) but hurt it from the controller's current
  /// configuration (90-93 % against 93-97 %), so 1/2 stays (README: factorizer v2).
  double randomize_probability = 0.5;
  std::uint64_t seed = 0;         ///< seeds the random restarts
  /// Record per-iteration similarities of the initialization that gave the returned configuration.
  bool trace = false;
  /// Initializations advanced together as one block (a round: K columns, GEMMs of (m x d)(d x K)): the
  /// first round holds the superposition (or current configuration) and K - 1 randomized ones; a round
  /// ends as soon as one member is accepted, and the best accepted similarity wins. max_inits still
  /// counts initializations per threshold. 16 by measurement on the tuning targets (README: factorizer v2).
  Index parallel = 16;
  /// At most this many initializations in all, then the best configuration so far (converged = false).
  Index budget = std::numeric_limits<Index>::max();
  /// Wall-clock limit in seconds, checked at every check of a round (inf: none).
  double deadline = std::numeric_limits<double>::infinity();
  /// Method::Exhaustive refuses codebooks of more configurations than this.
  double exhaustive_limit = 2e7;
  /// Pair ascent of the returned configuration: for every pair of factors, the best entries of both with
  /// the others fixed (one (m_k x d)(d x m_l) product a pair), while the similarity rises. A decoded
  /// configuration is already a coordinate-wise optimum; moving two factors at once leaves it (README).
  bool polish = true;
  /// The pair ascent also starts from the next-best decodings that differ from the best in 3 or more
  /// factors (this many ascents in all, the best's first; those within one pair move of the best are
  /// covered by its own ascent); the highest similarity reached wins.
  Index polish_candidates = 2;
  /// Resonator: decode each factor from its unbound estimate u = p (.) prod conj(others) by |b^H u|, the
  /// product its cleanup computes anyway, instead of from the cleaned-up estimate by a further product.
  bool decode_unbound = true;
  /// Resonator with Projection::Pinv: a ridge-regularized projection B (B^H B + lambda I)^-1 B^H u instead of
  /// B B^+ u, lambda = ridge times the mean of diag(B^H B) (0: the pseudo-inverse). 0.03: on the tuning
  /// targets the first round accepted 96 % of the paper's arm's targets (93 % with 0), 99 % of the
  /// constrained arm's (93 %), and ring12 took 92 ms per target against 131 (README).
  double ridge = 0.03;
};

/// Throws unless the settings are usable; the message names the setting and its bad value.
void check_config(const FactorizeConfig& c);

}  // namespace cmlarm

// Factorizing a product hypervector into one codebook entry per factor (paper Sec. III.C).
//
// Given codebooks B_1..B_n (d x m_k each, the node states of the segment CMLs) and p ~ b_1 (.) ... (.) b_n,
// find one index per codebook. Two iterative methods, one restart policy:
//
//   resonator (Eq. 16):  x_k <- f( B_k B_k^H ( p (.) prod_{j != k} conj(x_j) ) ),  f = elementwise x/|x|
//   modern Hopfield (Eq. 19):  x_k <- B_k softmax( beta * sim(B_k, p (.) prod_{j != k} conj(x_j)) )
//
// Decoding: the index of each factor is the entry with the largest *magnitude* of complex similarity
// |b^H x| / (|b| |x|), so an estimate that settled on a phase-rotated or anti-parallel entry (-b, the
// paper's Fig. 5a remark) still decodes to b. The decoded configuration is accepted when the similarity
// of the product of its entries with p reaches the threshold (real part by default, Acceptance::Magnitude
// for |.|).
//
// Restart policy (Sec. III.C): at most max_iterations per initialization; the first initialization
// is the superposition of each codebook (or the given current configuration), later ones replace a
// random subset of the factors (each with probability 1/2, at least one) by random phasors (phases on a
// grid of 4,096 steps). After max_inits initializations without an accepted solution the threshold drops by threshold_step, down
// to threshold_floor. The best configuration seen so far is kept: when the threshold drops it is
// accepted at once if it clears the new threshold. At the floor the search stops and returns the best
// configuration seen, with converged = false. So a factorization always ends, after at most
// max_inits * (2 + (threshold - floor) / step) initializations (the floor is always the last level tried).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

/// n codebooks of possibly different sizes, all of dimension d (no padding).
template <class T>
class Codebooks {
 public:
  explicit Codebooks(std::vector<Matrix<T>> books);
  Index dim() const { return books_.front().rows(); }
  Index count() const { return static_cast<Index>(books_.size()); }
  Index size(Index k) const { return books_[static_cast<std::size_t>(k)].cols(); }
  const Matrix<T>& operator[](Index k) const { return books_[static_cast<std::size_t>(k)]; }
  const std::vector<Matrix<T>>& books() const { return books_; }
  /// (B_k^+)^T (d x m_k), computed once at construction, for the resonator's Projection::Pinv.
  /// Stored transposed so that B^+ u runs as m_k dot products of length d.
  const Matrix<T>& pinv_transposed(Index k) const { return pinvs_[static_cast<std::size_t>(k)]; }
  /// The Gram matrix B_k^H B_k (m_k x m_k): B^H u = (B^H B) (B^+ u) for any u, so the resonator decodes
  /// from its cleanup's coefficients without a further product with the codebook.
  const Matrix<T>& gram(Index k) const { return grams_[static_cast<std::size_t>(k)]; }
  /// Column norms of codebook k.
  const Eigen::VectorXd& norms(Index k) const { return norms_[static_cast<std::size_t>(k)]; }
  /// Is every entry of every codebook a unit phasor (|b_ij| = 1 within 1e-4)? Then every product has norm sqrt(d).
  bool unit_modulus() const { return unit_modulus_; }
  /// The product of one entry per codebook (Eq. 17).
  Vector<T> product(const std::vector<Index>& indices) const;
  /// Number of configurations, prod m_k (as a double: it can be large).
  double configurations() const;
  void check_indices(const std::vector<Index>& indices, const std::string& name) const;

 private:
  std::vector<Matrix<T>> books_, pinvs_, grams_;
  std::vector<Eigen::VectorXd> norms_;
  bool unit_modulus_ = true;
};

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

/// What a factorization achieved.
struct FactorizeResult {
  std::vector<Index> indices;         ///< one per codebook
  double similarity = 0.0;            ///< sim(decoded product, p) by the acceptance measure
  double similarity_real = 0.0;       ///< Re(p^H p_hat) / d
  double similarity_magnitude = 0.0;  ///< |p^H p_hat| / d
  double threshold = 0.0;             ///< the threshold in force when it ended
  Index inits = 0;                    ///< initializations run, in all
  Index iterations = 0;               ///< iterations run, in all
  Index first_init_iterations = 0;    ///< iterations of the first initialization
  bool converged = false;             ///< accepted at a threshold >= threshold_floor
  bool first_init = false;            ///< accepted on the first initialization at the first threshold
  bool first_round = false;           ///< accepted in the first round (of `parallel` initializations)
  Index rounds = 0;                   ///< rounds run
  bool polished = false;              ///< the pair ascent (config.polish) changed the configuration
  std::string reason;
  /// |similarity| of each factor's final estimate with its decoded entry (the paper's Fig. 8a/d).
  std::vector<double> factor_similarities;
  /// With config.trace: for each codebook, (iterations + 1) x m_k real similarities Re(b^H x)/(|b||x|)
  /// of the estimate with every entry, from the start of the last initialization (Fig. 5).
  std::vector<Eigen::MatrixXd> trace;
};

/// Which decoded configurations may be accepted (for an arm with limits: the valid ones).
using Admissible = std::function<bool(const std::vector<Index>&)>;

/// Factorizes p. `current` (optional, one index per codebook) seeds the first initialization.
/// `admissible` (optional) rejects configurations as if they had missed the threshold; when no
/// admissible configuration is ever decoded, the result has no indices and converged = false.
template <class T>
FactorizeResult factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                          const FactorizeConfig& config = {}, const std::vector<Index>& current = {},
                          const Admissible& admissible = {});

/// Factorizes the columns of targets (d x N). Target i uses seed config.seed + i, so the results do
/// not depend on the thread count; threads = 0 uses the hardware's.
template <class T>
std::vector<FactorizeResult> factorize_batch(const Codebooks<T>& books, const Eigen::Ref<const Matrix<T>>& targets,
                                             const FactorizeConfig& config = {}, unsigned threads = 0,
                                             const std::vector<std::vector<Index>>& current = {});

/// Runs `inits` initializations at the config's threshold (no relaxation; the first one from the
/// superposition or `current`, the rest randomized) and returns the distinct accepted configurations,
/// best similarity first.
template <class T>
std::vector<FactorizeResult> factorize_solutions(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                                 Index inits, const FactorizeConfig& config = {},
                                                 const std::vector<Index>& current = {});

/// The configuration of `candidates` that changes the state indices least from `current`: the sum
/// over factors of the index distance, on a ring of m_k states where ring[k] is true, else |i - j|.
/// Ties go to the higher similarity. Returns the position in candidates, or -1 if it is empty.
Index closest_configuration(const std::vector<std::vector<Index>>& candidates, const std::vector<Index>& current,
                            const std::vector<Index>& sizes, const std::vector<bool>& ring);

/// The exhaustive reference: the configuration of largest similarity with p over the full product of
/// the codebooks, and how many configurations reach `threshold`.
struct ExhaustiveResult {
  std::vector<Index> indices;
  double similarity = 0.0;
  double configurations = 0.0;
  Index above_threshold = 0;
};
template <class T>
ExhaustiveResult exhaustive_search(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                   double threshold = 0.99, Acceptance acceptance = Acceptance::Real);

void check_config(const FactorizeConfig& c);

}  // namespace cmlarm

// Cognitive map learner (paper Sec. II.A, III.B; Stöckl, Yang and Maass 2024).
//
// A CML over a directed graph of n nodes and e edges holds
//   S   (d x n)  node states, one column per node,
//   A   (d x e)  edge actions; for a constructed CML a_e = s_to - s_from (Eq. 2, 13-14),
//   G   (e x n)  gating: G(e, i) = 1 when edge e leaves node i and is available now,
//   A^+ (e x d)  the Moore-Penrose pseudo-inverse of A, computed once (in double precision).
// One planning step from the current state s_t towards the desired state s_d (Eq. 3-4):
//   u = Re(A^+ (s_d - s_t)),  e* = argmax over edges with G(e, i_t) = 1 of u_e,
//   s_t+1 = s_t + a_e*, cleaned up (Eq. 6) to the nearest node state.
// The real part is taken because A^+ (s_d - s_t) is, for a constructed CML, the minimum-norm edge
// flow from t to d, a real vector up to rounding; for learned (real) CMLs it is real outright.
//
// Availability: blocking a node or an edge only changes G (and which edges the gating admits). The
// planner's utility then uses the pseudo-inverse of the open actions, recomputed once per change and
// cached, so that the minimum-norm flow routes around the block. It is computed from the actions' Gram
// matrix A^H A, kept from the start (e x e): M^+ = (M^H M)^+ M^H for M the open columns of A, the e_o x e_o
// eigenproblem of the open block in place of an SVD of d x e_o (benchmarks/bench_cml.py), so that a
// controller can block and unblock per move (CMLs of more than kGramEdges edges use the SVD); with the unrestricted A^+ the greedy
// step walks up to the block and turns back and forth. An action is open when its edge and its reverse
// are available and neither end node is blocked: the flow can run an edge backwards, so a one-way
// block is first treated as a cut link; only when the goal is reachable through one-way links alone
// does the plan use the pseudo-inverse of every available action (the gating never admits a blocked
// edge either way).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cmlarm/fpe.hpp"
#include "cmlarm/hypervector.hpp"
#include "cmlarm/lock.hpp"

namespace cmlarm {

/// A directed edge from node `from` to node `to`.
struct Edge {
  Index from = 0;
  Index to = 0;
};

/// Throws unless every edge names nodes in 0..n-1.
void check_edges(const std::vector<Edge>& edges, Index n);

/// Why a plan ended.
enum class PlanStatus { Arrived, Unreachable, MaxSteps, Loop, NoAction, Lost };
const char* to_string(PlanStatus s);

/// The outcome of CML planning: the visited nodes (start first), the edges taken, and why it ended.
template <class T>
struct Plan {
  PlanStatus status = PlanStatus::MaxSteps;
  std::vector<Index> nodes;  ///< node indices, from the start to the last node reached
  std::vector<Index> edges;  ///< edge indices taken, nodes.size() - 1 of them
  Matrix<T> states;          ///< d x nodes.size() predicted states s_t (only when asked for)
  std::string reason;        ///< human-readable account of the end
  bool arrived() const { return status == PlanStatus::Arrived; }
  Index steps() const { return static_cast<Index>(edges.size()); }
};

/// Planner settings, with defaults.
struct PlanConfig {
  Index max_steps = 1000;           ///< hard bound on the number of steps
  double cleanup_threshold = 0.3;   ///< Eq. 6 threshold for inputs and for each predicted state
  bool keep_states = false;         ///< record the predicted state vectors in Plan::states
  /// Take the winner among edges to nodes not yet visited in this plan, when there is one. The
  /// plain step (false) is deterministic in the current node alone, so a revisit means a loop and
  /// the plan stops; with memory a plan can leave a local trap on a general graph. It never changes
  /// a plan that visits no node twice, so ring and line plans are the same either way.
  bool avoid_revisits = true;
};

/// Throws unless max_steps >= 0 and cleanup_threshold is finite.
void check_config(const PlanConfig& c);

/// Size limits of a CML, checked before any table is allocated: it keeps n x n and n x e tables of
/// doubles, a pseudo-inverse from an SVD of the d x e actions and, up to kGramEdges edges, the e x e Gram
/// matrix of the actions (complex double) and one e x e table per blocked pseudo-inverse.
constexpr Index kMaxNodes = 4096;
constexpr Index kMaxEdges = 16384;
/// Two node states more similar than this (real cosine) cannot be told apart by the cleanup: refused.
constexpr double kMaxNodeSimilarity = 0.999;
/// CMLs of at most this many edges keep the e x e Gram matrix of their actions (16 MB at this size, and as
/// much again per blocked table) and compute a block's pseudo-inverse from it; larger ones take an SVD of the
/// open actions per change.
constexpr Index kGramEdges = 1024;
/// The blocked pseudo-inverse's cut: singular values below this fraction of the largest are dropped (the
/// Gram route's eigenvalues below its square). Above pseudo_inverse's default (1e-6), for the margin the
/// eigenvalues of a Gram matrix of up to kGramEdges columns need against their rounding (some k x 1e-16).
constexpr double kBlockedRcond = 1e-5;

template <class T>
class Cml {
 public:
  /// A constructed CML: actions a_e = s_to - s_from (Eq. 2). node_angles (optional, n entries) is
  /// the index-to-angle dictionary of an arm segment or a rotating base.
  Cml(Matrix<T> states, std::vector<Edge> edges, Eigen::VectorXd node_angles = {});
  /// A CML with given actions (a learned one): actions is d x e, edge e has action column e.
  Cml(Matrix<T> states, Matrix<T> actions, std::vector<Edge> edges, Eigen::VectorXd node_angles = {});

  Index dim() const { return states_.rows(); }
  Index num_nodes() const { return states_.cols(); }
  Index num_edges() const { return actions_.cols(); }
  const Matrix<T>& states() const { return states_; }
  const Matrix<T>& actions() const { return actions_; }
  const std::vector<Edge>& edges() const { return edges_; }
  const Eigen::VectorXd& node_angles() const { return angles_; }
  /// The e x n gating matrix as it is now (blocked edges and edges into blocked nodes are 0).
  Eigen::MatrixXd gating() const;
  /// The e x d pseudo-inverse of the full action matrix.
  const Matrix<T>& pinv() const { return full_.pinv; }

  /// A copy taken under this CML's lock (a plain copy does not lock: another thread may be blocking it).
  Cml snapshot() const;
  /// The edge from e's end back to its start, or -1.
  Index reverse_edge(Index e) const;

  // Availability (changes G only).
  void block_node(Index i);
  /// Blocks every node listed at once: one pseudo-inverse instead of one per node. Throws, blocking none, when
  /// any is out of range.
  void block_nodes(const std::vector<Index>& nodes);
  /// Blocks (blocked = true) or unblocks the nodes and the edges listed, at once (one pseudo-inverse); throws,
  /// changing none, when any is out of range.
  void set_blocked(const std::vector<Index>& nodes, const std::vector<Index>& edges, bool blocked);
  void unblock_node(Index i);
  void block_edge(Index e);
  void unblock_edge(Index e);
  void unblock_all();
  bool node_blocked(Index i) const;
  bool edge_blocked(Index e) const;
  /// Is any node or edge blocked?
  bool any_blocked() const {
    const ReadLock lock(this, mutex_);
    return any_blocked_;
  }
  /// True when edge e is unblocked and leads to an unblocked node.
  bool edge_available(Index e) const;

  /// Eq. 6 against the node states, by cosine similarity (Re(s^H q) / d for phasor states).
  Match locate(const Eigen::Ref<const Vector<T>>& state, double threshold) const;
  /// The node whose angle is nearest to `angle` (radians, on the circle); needs node_angles.
  Index nearest_node(double angle) const;

  /// The edge chosen by one step (Eq. 3-4) from node `current` towards the state `desired`, or -1
  /// when no edge is available there. With `visited` (one flag per node), the winner is taken among
  /// the edges to unvisited nodes when there is any.
  /// pinv: the pseudo-inverse to use (default: that of the open actions, see above).
  Index choose_edge(Index current, const Eigen::Ref<const Vector<T>>& desired,
                    const std::vector<char>* visited = nullptr, const Matrix<T>* pinv = nullptr) const;
  /// The utility vector u = Re(P (s_d - s_t)), e entries; P as for choose_edge.
  Eigen::VectorXd utility(const Eigen::Ref<const Vector<T>>& current,
                          const Eigen::Ref<const Vector<T>>& desired, const Matrix<T>* pinv = nullptr) const;

  /// Plans from node `start` to node `goal`.
  Plan<T> plan(Index start, Index goal, const PlanConfig& config = {}) const;
  /// Plans between (possibly noisy) states, each first cleaned up to a node; a state whose best
  /// similarity is below config.cleanup_threshold is rejected (std::invalid_argument).
  Plan<T> plan(const Eigen::Ref<const Vector<T>>& start, const Eigen::Ref<const Vector<T>>& goal,
               const PlanConfig& config = {}) const;

  /// Hop counts of the shortest paths from `start` over the available edges (-1: unreachable).
  std::vector<Index> hops_from(Index start) const;

 private:
  void init();  // checks angles, resets availability, computes A^+
  void check_node(Index i, const std::string& name) const;
  void check_edge(Index e, const std::string& name) const;
  void refresh_available();
  /// Every unblocked node reaches every other over the available edges (then a plan between two unblocked
  /// nodes needs no search to know its goal is reachable); recomputed with the blocks.
  bool all_reach_all() const;
  /// A pseudo-inverse and its utilities towards every node from every node: Re(P S), e x n. The pseudo-inverse
  /// is either explicit (pinv, e x d) or, for open actions M, (M^H M)^+ (reduced, e x e) to apply to A^H v.
  struct NodeTables {
    Matrix<T> pinv;
    Matrix<c128> reduced;
    Eigen::MatrixXd utility;
    bool empty() const { return pinv.size() == 0 && reduced.size() == 0; }
  };
  bool link_open(Index e) const;  // e and its reverse available, neither end blocked
  NodeTables make_tables(Matrix<T> pinv) const;
  /// The tables of the actions whose edges `keep` says are open (the other columns taken as zero).
  template <class Keep>
  NodeTables masked_tables(Keep keep) const;
  /// The tables a plan from start to goal uses.
  const NodeTables& tables_for(Index start, Index goal) const;
  /// Gating and winner-take-all over the edges leaving `current`.
  Index pick(Index current, const Eigen::Ref<const Eigen::VectorXd>& u, const std::vector<char>* visited) const;

  Matrix<T> states_, actions_;
  NodeTables full_, open_, directed_;  // open_ and directed_: for the current blocks (empty when none)
  Eigen::MatrixXd gram_, state_action_;  // Re(S^H S) (n x n), Re(S^H A) (n x e)
  Matrix<c128> action_gram_, action_state_;  // A^H A (e x e), A^H S (e x n); empty beyond kGramEdges
  Eigen::VectorXd predicted_norms_;      // |s_from(e) + a_e| per edge
  std::vector<std::vector<Index>> out_edges_;
  std::vector<Edge> edges_;
  Eigen::VectorXd angles_, state_norms_;
  std::vector<char> node_blocked_, edge_blocked_;
  std::vector<Index> reverse_;  // the edge with from and to swapped, or -1
  bool any_blocked_ = false;
  bool connected_ = false;  // all_reach_all() as of the last change of blocks
  /// Readers (plans, gating, availability) share it; block / unblock exclude them (see lock.hpp).
  mutable ObjectMutex mutex_;
};

// ---- Graphs -------------------------------------------------------------------------------------

/// Bidirectional ring over m nodes: edges (k -> k+1) for k = 0..m-1, then (k+1 -> k) (Eq. 13-14).
std::vector<Edge> ring_edges(Index m);
/// The ring without the two edges between the first and the last node.
std::vector<Edge> linear_edges(Index m);
/// A random connected undirected graph (each link both ways) with n nodes and every degree in
/// [min_degree, max_degree] where possible: a random spanning tree plus random extra links.
std::vector<Edge> random_connected_graph(Index n, Index min_degree, Index max_degree, std::uint64_t seed);
/// Breadth-first hop counts from start over the edges (-1: unreachable).
std::vector<Index> bfs_hops(Index n, const std::vector<Edge>& edges, Index start);

// ---- Builders for arm segments and the rotating base ----------------------------------------------

/// Angles of an arm segment's m states. For a ring: offset + 2 pi k / m, k = 0..m-1 (Eq. 10).
/// For a linear graph: m angles evenly spaced from start to stop inclusive (Eq. 25: a range
/// [0, span] shifted by an offset).
Eigen::VectorXd ring_angles(Index m, double offset = 0.0);
Eigen::VectorXd range_angles(Index m, double start, double stop);

/// The CML of an arm segment of length r whose node states are the FPE of its end point at each
/// angle (Eq. 11-12), over a ring (Eq. 13-14) or a linear graph.
template <class T>
Cml<T> segment_cml(const Encoder& encoder, const Eigen::VectorXd& angles, double radius, bool ring);
template <class T>
Cml<T> ring_cml(const Encoder& encoder, Index m, double radius = 1.0, double offset = 0.0);
template <class T>
Cml<T> linear_cml(const Encoder& encoder, Index m, double radius, double start, double stop);

/// The rotating base's circular-coded CML (Eq. 21-24): m circular states on a ring with node
/// angles offset + 2 pi k / m (the index-to-angle dictionary). Planning uses the ring's difference
/// actions (Eq. 2); circular_step() of the states is the forward action of Eq. 23, its conjugate the
/// backward one (Eq. 24).
template <class T>
Cml<T> circular_cml(Index d, Index m, std::uint64_t seed, double offset = 0.0, bool literal = false);

// ---- Learning ---------------------------------------------------------------------------------

/// Settings of the local prediction-learning rule of Stöckl, Yang and Maass (2024).
struct LearnConfig {
  Index d = 1024;              ///< dimension of the learned states
  Index walks = 200;           ///< random walks per epoch
  Index walk_length = 32;      ///< steps per walk
  /// Passes over the same walks. 40, not the 10 of the Maass group's notebook: with 10, plans on
  /// learned rings of 23 and 29 nodes arrived for only 75 % and 36 % of 300 random pairs (seed 1),
  /// and on a 32-node random graph for 85 %; with 40, for 100 % (cmlarm experiment cml).
  Index epochs = 40;
  double eta_q = 0.1;          ///< learning rate of the states S
  double eta_v = 0.01;         ///< learning rate of the actions A
  double init_q = 1.0;         ///< standard deviation of the initial S entries
  double init_v = 0.1;         ///< standard deviation of the initial A entries
  std::uint64_t seed = 0;
};

/// Trains S and A from random walks on the graph. For each transition (i --e--> j) the prediction
/// error is err = (s_j - s_i) - a_e; the rule moves a_e towards the observed change,
/// a_e += eta_v err, and the next state towards the prediction, s_j -= eta_q err. Gating is the
/// graph's (an edge is available at the node it leaves). The states are real, stored as T.
template <class T>
Cml<T> learn_cml(Index n, const std::vector<Edge>& edges, const LearnConfig& config);

/// A standard normal draw by Box-Muller from the portable uniform generator.
double normal(Rng& rng);

}  // namespace cmlarm

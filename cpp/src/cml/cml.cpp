// The cognitive map learner itself: its tables, blocks, edge choice and planning (Eq. 3-6). Its graphs,
// builders and learning are in cml_graphs.cpp, cml_builders.cpp and cml_learning.cpp.
#include "cmlarm/cml.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "common/pi.hpp"

namespace cmlarm {

namespace {

double wrap_angle(double a) {  // to (-pi, pi]
  a = std::fmod(a, kTwoPi);
  if (a > kTwoPi / 2) a -= kTwoPi;
  if (a <= -kTwoPi / 2) a += kTwoPi;
  return a;
}
}  // namespace

void check_config(const PlanConfig& c) {
  if (c.max_steps < 0) fail("max_steps", "is " + show(c.max_steps) + "; must be >= 0");
  if (!std::isfinite(c.cleanup_threshold)) fail("cleanup_threshold", "is " + show(c.cleanup_threshold) + "; must be finite");
}

void check_edges(const std::vector<Edge>& edges, Index n) {
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (edges[e].from < 0 || edges[e].from >= n || edges[e].to < 0 || edges[e].to >= n)
      fail("edges", "edge " + show(e) + " (" + show(edges[e].from) + " -> " + show(edges[e].to) +
                        ") names a node outside 0.." + show(n - 1));
}

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::Arrived: return "arrived";
    case PlanStatus::Unreachable: return "unreachable";
    case PlanStatus::MaxSteps: return "max_steps";
    case PlanStatus::Loop: return "loop";
    case PlanStatus::NoAction: return "no_action";
    case PlanStatus::Lost: return "lost";
  }
  return "unknown";
}

namespace {
void check_size(Index nodes, std::size_t edges) {
  if (nodes > kMaxNodes)
    fail("states", "has " + show(nodes) + " nodes; a CML has at most " + show(kMaxNodes) +
                       " (it keeps n x n and n x e tables)");
  if (static_cast<Index>(edges) > kMaxEdges)
    fail("edges", "has " + show(edges) + " edges; a CML has at most " + show(kMaxEdges));
}
}  // namespace

template <class T>
Cml<T>::Cml(Matrix<T> states, std::vector<Edge> edges, Eigen::VectorXd node_angles)
    : states_(std::move(states)), edges_(std::move(edges)), angles_(std::move(node_angles)) {
  check_size(states_.cols(), edges_.size());
  require_nonempty(states_, "states");
  require_finite(states_, "states");
  if (edges_.empty()) fail("edges", "is empty; a CML needs at least one edge");
  check_edges(edges_, states_.cols());
  actions_.resize(states_.rows(), static_cast<Index>(edges_.size()));
  for (std::size_t e = 0; e < edges_.size(); ++e)
    actions_.col(static_cast<Index>(e)) = states_.col(edges_[e].to) - states_.col(edges_[e].from);
  if (!actions_.allFinite()) fail("states", "are too large: the differences between node states overflow");
  init();
}

template <class T>
Cml<T>::Cml(Matrix<T> states, Matrix<T> actions, std::vector<Edge> edges, Eigen::VectorXd node_angles)
    : states_(std::move(states)), actions_(std::move(actions)), edges_(std::move(edges)),
      angles_(std::move(node_angles)) {
  check_size(states_.cols(), edges_.size());
  require_nonempty(states_, "states");
  require_finite(states_, "states");
  require_nonempty(actions_, "actions");
  require_finite(actions_, "actions");
  require_rows(actions_, states_.rows(), "actions");
  if (static_cast<Index>(edges_.size()) != actions_.cols())
    fail("edges", "has " + show(edges_.size()) + " edges but actions has " + show(actions_.cols()) + " columns");
  check_edges(edges_, states_.cols());
  init();
}

template <class T>
void Cml<T>::init() {
  if (angles_.size() != 0 && angles_.size() != states_.cols())
    fail("node_angles", "has " + show(angles_.size()) + " entries for " + show(states_.cols()) + " nodes");
  require_finite(angles_, "node_angles");
  node_blocked_.assign(static_cast<std::size_t>(num_nodes()), 0);
  edge_blocked_.assign(edges_.size(), 0);
  full_ = make_tables(pseudo_inverse<T>(actions_));
  out_edges_.assign(static_cast<std::size_t>(num_nodes()), {});
  for (std::size_t e = 0; e < edges_.size(); ++e) out_edges_[static_cast<std::size_t>(edges_[e].from)].push_back(static_cast<Index>(e));
  gram_ = (states_.adjoint() * states_).real().template cast<double>();
  state_action_ = (states_.adjoint() * actions_).real().template cast<double>();
  action_gram_ = Matrix<c128>();
  action_state_ = Matrix<c128>();
  if (num_edges() <= kGramEdges) {
    const Matrix<c128> a = actions_.template cast<c128>();
    action_gram_ = a.adjoint() * a;
    action_state_ = a.adjoint() * states_.template cast<c128>();
  }
  predicted_norms_.resize(num_edges());
  for (Index e = 0; e < num_edges(); ++e)
    predicted_norms_(e) = static_cast<double>((states_.col(edges_[static_cast<std::size_t>(e)].from) + actions_.col(e)).norm());
  reverse_.assign(edges_.size(), -1);
  for (std::size_t e = 0; e < edges_.size(); ++e)
    for (std::size_t r = 0; r < edges_.size(); ++r)
      if (edges_[r].from == edges_[e].to && edges_[r].to == edges_[e].from) reverse_[e] = static_cast<Index>(r);
  state_norms_ = states_.colwise().norm().transpose().template cast<double>();
  for (Index i = 0; i < num_nodes(); ++i) {
    if (state_norms_(i) == 0.0) fail("states", "column " + show(i) + " is zero");
    if (!std::isfinite(state_norms_(i)) || !gram_.col(i).allFinite())
      fail("states", "column " + show(i) + " is too large: its norm overflows (" + show(state_norms_(i)) + ")");
  }
  // Nodes the cleanup cannot tell apart (a linear range of 2 pi whose ends coincide, a radius or a
  // bandwidth that puts all states at one point) would make plans land on the wrong node.
  for (Index j = 1; j < num_nodes(); ++j)
    for (Index i = 0; i < j; ++i) {
      const double c = gram_(i, j) / (state_norms_(i) * state_norms_(j));
      if (c > kMaxNodeSimilarity)
        fail("states", "nodes " + show(i) + " and " + show(j) + " are indistinguishable (similarity " + show(c) +
                           " > " + show(kMaxNodeSimilarity) + "): fewer states, a larger radius or span, or a smaller bandwidth");
    }
  connected_ = all_reach_all();
}

template <class T>
bool Cml<T>::all_reach_all() const {
  Index first = 0;
  while (first < num_nodes() && node_blocked_[static_cast<std::size_t>(first)]) ++first;
  if (first == num_nodes()) return false;
  std::vector<Edge> forward, backward;
  for (Index e = 0; e < num_edges(); ++e) {
    const Edge& ed = edges_[static_cast<std::size_t>(e)];
    if (edge_blocked_[static_cast<std::size_t>(e)] || node_blocked_[static_cast<std::size_t>(ed.to)] ||
        node_blocked_[static_cast<std::size_t>(ed.from)])
      continue;
    forward.push_back(ed);
    backward.push_back(Edge{ed.to, ed.from});
  }
  const auto there = bfs_hops(num_nodes(), forward, first), back = bfs_hops(num_nodes(), backward, first);
  for (Index i = 0; i < num_nodes(); ++i)
    if (!node_blocked_[static_cast<std::size_t>(i)] && (there[static_cast<std::size_t>(i)] < 0 || back[static_cast<std::size_t>(i)] < 0))
      return false;
  return true;
}

template <class T>
void Cml<T>::check_node(Index i, const std::string& name) const {
  if (i < 0 || i >= num_nodes()) fail(name, "is " + show(i) + "; nodes are 0.." + show(num_nodes() - 1));
}

template <class T>
void Cml<T>::check_edge(Index e, const std::string& name) const {
  if (e < 0 || e >= num_edges()) fail(name, "is " + show(e) + "; edges are 0.." + show(num_edges() - 1));
}

template <class T>
Eigen::MatrixXd Cml<T>::gating() const {
  const ReadLock lock(this, mutex_);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(num_edges(), num_nodes());
  for (Index e = 0; e < num_edges(); ++e)
    if (edge_available(e)) g(e, edges_[static_cast<std::size_t>(e)].from) = 1.0;
  return g;
}

template <class T>
bool Cml<T>::node_blocked(Index i) const {
  const ReadLock lock(this, mutex_);
  check_node(i, "node");
  return node_blocked_[static_cast<std::size_t>(i)] != 0;
}

template <class T>
bool Cml<T>::edge_blocked(Index e) const {
  const ReadLock lock(this, mutex_);
  check_edge(e, "edge");
  return edge_blocked_[static_cast<std::size_t>(e)] != 0;
}

template <class T>
bool Cml<T>::edge_available(Index e) const {
  const ReadLock lock(this, mutex_);
  return !edge_blocked(e) && !node_blocked(edges_[static_cast<std::size_t>(e)].to);
}

template <class T>
bool Cml<T>::link_open(Index e) const {
  const Index r = reverse_[static_cast<std::size_t>(e)];
  return edge_available(e) && !node_blocked(edges_[static_cast<std::size_t>(e)].from) && (r < 0 || edge_available(r));
}

template <class T>
void Cml<T>::refresh_available() {
  any_blocked_ = std::any_of(node_blocked_.begin(), node_blocked_.end(), [](char c) { return c; }) ||
                 std::any_of(edge_blocked_.begin(), edge_blocked_.end(), [](char c) { return c; });
  open_ = NodeTables{};
  directed_ = NodeTables{};
  connected_ = all_reach_all();
  if (!any_blocked_) return;
  // The minimum-norm flow may run an edge backwards (a negative utility), so the first choice keeps
  // only links open both ways; a one-way link would otherwise let the flow pass the block.
  open_ = masked_tables([&](Index e) { return link_open(e); });
  bool one_way = false;
  for (Index e = 0; e < num_edges() && !one_way; ++e)
    one_way = edge_available(e) && !node_blocked(edges_[static_cast<std::size_t>(e)].from) && !link_open(e);
  if (one_way)
    directed_ = masked_tables([&](Index e) {
      return edge_available(e) && !node_blocked(edges_[static_cast<std::size_t>(e)].from);
    });
}

template <class T>
template <class Keep>
typename Cml<T>::NodeTables Cml<T>::masked_tables(Keep keep) const {
  std::vector<Index> kept;
  for (Index e = 0; e < num_edges(); ++e)
    if (keep(e)) kept.push_back(e);
  const auto k = static_cast<Index>(kept.size());
  if (action_gram_.size() == 0) {  // beyond kGramEdges: an SVD of the open actions
    Matrix<T> masked = Matrix<T>::Zero(dim(), num_edges());
    for (Index e : kept) masked.col(e) = actions_.col(e);
    return make_tables(masked.isZero(0) ? Matrix<T>(Matrix<T>::Zero(num_edges(), dim())) : pseudo_inverse<T>(masked, kBlockedRcond));
  }
  // M^+ = (M^H M)^+ M^H: the eigenvalues of M^H M are M's squared singular values, so the SVD's cut
  // (singular values above kBlockedRcond of the largest) is eigenvalues above its square of the largest.
  Matrix<c128> g(k, k);
  for (Index i = 0; i < k; ++i)
    for (Index j = 0; j < k; ++j) g(i, j) = action_gram_(kept[static_cast<std::size_t>(i)], kept[static_cast<std::size_t>(j)]);
  Matrix<c128> inv = Matrix<c128>::Zero(k, k);
  if (k > 0) {
    const Eigen::SelfAdjointEigenSolver<Matrix<c128>> eig(g);
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const double cut = kBlockedRcond * kBlockedRcond * std::max(0.0, lambda.maxCoeff());
    Eigen::VectorXd w = Eigen::VectorXd::Zero(k);
    for (Index i = 0; i < k; ++i)
      if (lambda(i) > cut && lambda(i) > 0) w(i) = 1.0 / lambda(i);
    inv = eig.eigenvectors() * w.asDiagonal() * eig.eigenvectors().adjoint();
  }
  NodeTables t;
  t.reduced = Matrix<c128>::Zero(num_edges(), num_edges());
  for (Index i = 0; i < k; ++i)
    for (Index j = 0; j < k; ++j) t.reduced(kept[static_cast<std::size_t>(i)], kept[static_cast<std::size_t>(j)]) = inv(i, j);
  t.utility = (t.reduced * action_state_).real();
  return t;
}

template <class T>
const typename Cml<T>::NodeTables& Cml<T>::tables_for(Index start, Index goal) const {
  if (!any_blocked_) return full_;
  if (directed_.empty()) return open_;
  // Only when the goal cannot be reached over links open both ways: use the one-way links too.
  std::vector<Edge> open;
  for (Index e = 0; e < num_edges(); ++e)
    if (link_open(e)) open.push_back(edges_[static_cast<std::size_t>(e)]);
  return bfs_hops(num_nodes(), open, start)[static_cast<std::size_t>(goal)] >= 0 ? open_ : directed_;
}

template <class T>
typename Cml<T>::NodeTables Cml<T>::make_tables(Matrix<T> pinv) const {
  NodeTables t;
  t.utility = (pinv * states_).real().template cast<double>();
  t.pinv = std::move(pinv);
  return t;
}

template <class T>
Cml<T> Cml<T>::snapshot() const {
  const ReadLock lock(this, mutex_);
  return *this;
}

template <class T>
Index Cml<T>::reverse_edge(Index e) const {
  check_edge(e, "edge");
  return reverse_[static_cast<std::size_t>(e)];
}

template <class T>
void Cml<T>::block_node(Index i) {
  const WriteLock lock(this, mutex_);
  check_node(i, "node");
  node_blocked_[static_cast<std::size_t>(i)] = 1;
  refresh_available();
}
template <class T>
void Cml<T>::block_nodes(const std::vector<Index>& nodes) {
  set_blocked(nodes, {}, true);
}
template <class T>
void Cml<T>::set_blocked(const std::vector<Index>& nodes, const std::vector<Index>& edges, bool blocked) {
  const WriteLock lock(this, mutex_);
  for (Index i : nodes) check_node(i, "node");
  for (Index e : edges) check_edge(e, "edge");
  for (Index i : nodes) node_blocked_[static_cast<std::size_t>(i)] = blocked;
  for (Index e : edges) edge_blocked_[static_cast<std::size_t>(e)] = blocked;
  refresh_available();
}
template <class T>
void Cml<T>::unblock_node(Index i) {
  const WriteLock lock(this, mutex_);
  check_node(i, "node");
  node_blocked_[static_cast<std::size_t>(i)] = 0;
  refresh_available();
}
template <class T>
void Cml<T>::block_edge(Index e) {
  const WriteLock lock(this, mutex_);
  check_edge(e, "edge");
  edge_blocked_[static_cast<std::size_t>(e)] = 1;
  refresh_available();
}
template <class T>
void Cml<T>::unblock_edge(Index e) {
  const WriteLock lock(this, mutex_);
  check_edge(e, "edge");
  edge_blocked_[static_cast<std::size_t>(e)] = 0;
  refresh_available();
}
template <class T>
void Cml<T>::unblock_all() {
  const WriteLock lock(this, mutex_);
  std::fill(node_blocked_.begin(), node_blocked_.end(), 0);
  std::fill(edge_blocked_.begin(), edge_blocked_.end(), 0);
  refresh_available();
}

template <class T>
Match Cml<T>::locate(const Eigen::Ref<const Vector<T>>& state, double threshold) const {
  require_rows(state, dim(), "state");
  require_finite(state, "state");
  if (!std::isfinite(threshold)) fail("threshold", "is " + show(threshold) + "; must be finite");
  // Cosine similarity: Re(s_i^H q) / (|s_i| |q|), the same as Re(s_i^H q) / d for phasor vectors,
  // and scale-free for learned states, whose norms drift during training.
  const double qn = static_cast<double>(state.norm());
  Match r;
  if (qn == 0.0) return r;
  const Eigen::VectorXd c = (states_.adjoint() * state).real().template cast<double>().cwiseQuotient(state_norms_) / qn;
  r.similarity = c.maxCoeff(&r.index);
  r.found = r.similarity >= threshold;
  return r;
}

template <class T>
Index Cml<T>::nearest_node(double angle) const {
  if (!std::isfinite(angle)) fail("angle", "is " + show(angle) + "; must be finite");
  if (angles_.size() == 0) fail("node_angles", "is empty; this CML has no index-to-angle dictionary");
  Index best = 0;
  double best_d = 1e300;
  for (Index i = 0; i < angles_.size(); ++i) {
    const double dd = std::abs(wrap_angle(angle - angles_(i)));
    if (dd < best_d - 1e-12) best_d = dd, best = i;
  }
  return best;
}

template <class T>
Eigen::VectorXd Cml<T>::utility(const Eigen::Ref<const Vector<T>>& current,
                                const Eigen::Ref<const Vector<T>>& desired, const Matrix<T>* pinv) const {
  const ReadLock lock(this, mutex_);
  require_rows(current, dim(), "current");
  require_rows(desired, dim(), "desired");
  if (pinv) return ((*pinv) * (desired - current)).real().template cast<double>();
  const NodeTables& t = any_blocked_ ? open_ : full_;
  if (t.pinv.size() != 0) return (t.pinv * (desired - current)).real().template cast<double>();
  // A^H v in double precision: its rounding would be amplified by (M^H M)^+'s condition number
  const Vector<c128> v = (desired - current).template cast<c128>();
  return (t.reduced * (actions_.template cast<c128>().adjoint() * v)).real();
}

template <class T>
Index Cml<T>::pick(Index current, const Eigen::Ref<const Eigen::VectorXd>& u, const std::vector<char>* visited) const {
  Index best = -1, best_fresh = -1;
  double best_u = -1e300, best_fresh_u = -1e300;
  for (Index e : out_edges_[static_cast<std::size_t>(current)]) {
    if (!edge_available(e)) continue;             // gating
    if (u(e) > best_u) best_u = u(e), best = e;   // winner-take-all, ties to the lowest index
    if (visited && !(*visited)[static_cast<std::size_t>(edges_[static_cast<std::size_t>(e)].to)] && u(e) > best_fresh_u)
      best_fresh_u = u(e), best_fresh = e;
  }
  return (visited && best_fresh >= 0) ? best_fresh : best;
}

template <class T>
Index Cml<T>::choose_edge(Index current, const Eigen::Ref<const Vector<T>>& desired,
                          const std::vector<char>* visited, const Matrix<T>* pinv) const {
  const ReadLock lock(this, mutex_);
  check_node(current, "current");
  return pick(current, utility(states_.col(current), desired, pinv), visited);
}

template <class T>
std::vector<Index> Cml<T>::hops_from(Index start) const {
  const ReadLock lock(this, mutex_);
  check_node(start, "start");
  std::vector<Edge> avail;
  for (Index e = 0; e < num_edges(); ++e)
    if (edge_available(e)) avail.push_back(edges_[static_cast<std::size_t>(e)]);
  return bfs_hops(num_nodes(), avail, start);
}

namespace {
/// The plan p, ended with status s for reason why; with config.keep_states, the states it met (kept).
template <class T>
Plan<T> finished_plan(const Plan<T>& p, PlanStatus s, std::string why, const std::vector<Vector<T>>& kept,
                      const PlanConfig& config, Index d) {
  Plan<T> out = p;
  out.status = s;
  out.reason = std::move(why);
  if (config.keep_states) {
    out.states.resize(d, static_cast<Index>(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i) out.states.col(static_cast<Index>(i)) = kept[i];
  }
  return out;
}
}  // namespace

template <class T>
Plan<T> Cml<T>::plan(Index start, Index goal, const PlanConfig& config) const {
  const ReadLock lock(this, mutex_);
  check_node(start, "start");
  check_node(goal, "goal");
  check_config(config);
  Plan<T> p;
  p.nodes.push_back(start);
  std::vector<Vector<T>> kept;
  if (config.keep_states) kept.push_back(states_.col(start));
  auto finish = [&](PlanStatus s, std::string why) { return finished_plan<T>(p, s, std::move(why), kept, config, dim()); };
  if (start == goal) return finish(PlanStatus::Arrived, "already at the goal");
  if (node_blocked(goal)) return finish(PlanStatus::Unreachable, "the goal node " + show(goal) + " is blocked");
  // Between two unblocked nodes of a graph whose unblocked nodes all reach one another, no search is needed.
  if (!(connected_ && !node_blocked(start)) && hops_from(start)[static_cast<std::size_t>(goal)] < 0)
    return finish(PlanStatus::Unreachable, "no available path from node " + show(start) + " to node " + show(goal));

  // Every state the planner meets is a node state, so Eq. 3 reduces to a difference of columns of
  // the precomputed table Re(A^+ S), and the cleanup of s_t + a_e (Eq. 4, 6) to precomputed
  // similarities: S^H (s_i + a_e) = S^H s_i + S^H a_e. The same numbers, O(n + e) per step.
  const NodeTables& tab = tables_for(start, goal);
  std::vector<char> visited(static_cast<std::size_t>(num_nodes()), 0);
  visited[static_cast<std::size_t>(start)] = 1;
  Eigen::VectorXd u(num_edges()), sim(num_nodes());
  Index cur = start, last_new = 0;
  for (Index step = 0; step < config.max_steps; ++step) {
    u = tab.utility.col(goal) - tab.utility.col(cur);
    const Index e = pick(cur, u, config.avoid_revisits ? &visited : nullptr);
    if (e < 0) return finish(PlanStatus::NoAction, "no available edge leaves node " + show(cur));
    sim = (gram_.col(cur) + state_action_.col(e)).cwiseQuotient(state_norms_) / predicted_norms_(e);
    Match m;
    m.similarity = sim.maxCoeff(&m.index);
    m.found = m.similarity >= config.cleanup_threshold;
    if (!m.found)
      return finish(PlanStatus::Lost, "the predicted state after edge " + show(e) +
                                          " matches no node (best similarity " + show(m.similarity) + ")");
    if (m.index != edges_[static_cast<std::size_t>(e)].to)  // an action that does not lead where its edge goes
      return finish(PlanStatus::Lost, "the predicted state after edge " + show(e) + " (" + show(cur) + " -> " +
                                          show(edges_[static_cast<std::size_t>(e)].to) + ") cleans up to node " +
                                          show(m.index) + "; the action does not lead to its edge's target");
    p.edges.push_back(e);
    p.nodes.push_back(m.index);
    if (config.keep_states) kept.push_back(states_.col(cur) + actions_.col(e));  // Eq. 4
    cur = m.index;
    if (cur == goal) return finish(PlanStatus::Arrived, "arrived in " + show(p.steps()) + " steps");
    if (!visited[static_cast<std::size_t>(cur)]) {
      visited[static_cast<std::size_t>(cur)] = 1;
      last_new = step;
    } else if (!config.avoid_revisits) {
      return finish(PlanStatus::Loop, "revisited node " + show(cur) + "; the memoryless planner would loop");
    } else if (step - last_new >= num_nodes()) {
      // The visited set has not grown for n steps: the walk is cycling among visited nodes.
      return finish(PlanStatus::Loop, "no new node in " + show(num_nodes()) + " steps (cycling near node " + show(cur) + ")");
    }
  }
  return finish(PlanStatus::MaxSteps, "stopped after max_steps = " + show(config.max_steps));
}

template <class T>
Plan<T> Cml<T>::plan(const Eigen::Ref<const Vector<T>>& start, const Eigen::Ref<const Vector<T>>& goal,
                     const PlanConfig& config) const {
  const ReadLock lock(this, mutex_);
  require_rows(start, dim(), "start");
  require_rows(goal, dim(), "goal");
  require_finite(start, "start");
  require_finite(goal, "goal");
  check_config(config);
  const Match a = locate(start, config.cleanup_threshold);
  if (!a.found)
    fail("start", "matches no node state (best similarity " + show(a.similarity) + " < cleanup threshold " +
                      show(config.cleanup_threshold) + ")");
  const Match b = locate(goal, config.cleanup_threshold);
  if (!b.found)
    fail("goal", "matches no node state (best similarity " + show(b.similarity) + " < cleanup threshold " +
                     show(config.cleanup_threshold) + ")");
  return plan(a.index, b.index, config);
}

template class Cml<c64>;
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template class Cml<c128>;
#endif

}  // namespace cmlarm

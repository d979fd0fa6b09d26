// Learning a CML's states and actions from random walks on its graph.
#include <cmath>

#include "cmlarm/cml.hpp"
#include "cmlarm/interrupt.hpp"
#include "common/pi.hpp"

namespace cmlarm {

double normal(Rng& rng) {
  double u1 = rng.uniform();
  while (u1 <= 0.0) u1 = rng.uniform();
  const double u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

template <class T>
Cml<T> learn_cml(Index n, const std::vector<Edge>& edges, const LearnConfig& c) {
  require_positive_count(n, "n");
  if (n < 2) fail("n", "is " + show(n) + "; need >= 2 nodes");
  require_positive_count(c.d, "d");
  require_positive_count(c.walks, "walks");
  require_positive_count(c.walk_length, "walk_length");
  require_positive_count(c.epochs, "epochs");
  for (auto [v, name] : {std::pair{c.eta_q, "eta_q"}, {c.eta_v, "eta_v"}, {c.init_q, "init_q"}, {c.init_v, "init_v"}})
    if (!(std::isfinite(v) && v > 0)) fail(name, "is " + show(v) + "; must be finite and > 0");
  if (edges.empty()) fail("edges", "is empty");
  std::vector<std::vector<Index>> out(static_cast<std::size_t>(n));
  check_edges(edges, n);
  for (std::size_t e = 0; e < edges.size(); ++e) out[static_cast<std::size_t>(edges[e].from)].push_back(static_cast<Index>(e));
  Rng rng(c.seed);
  Eigen::MatrixXd q(c.d, n), v(c.d, static_cast<Index>(edges.size()));
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < c.d; ++i) q(i, j) = c.init_q * normal(rng);
  for (Index j = 0; j < v.cols(); ++j)
    for (Index i = 0; i < c.d; ++i) v(i, j) = c.init_v * normal(rng);
  // The walks, drawn once and replayed every epoch.
  std::vector<Index> walk_edges;
  for (Index w = 0; w < c.walks; ++w) {
    Index cur = static_cast<Index>(rng.below(static_cast<std::uint64_t>(n)));
    for (Index t = 0; t < c.walk_length; ++t) {
      const auto& choices = out[static_cast<std::size_t>(cur)];
      if (choices.empty()) break;
      const Index e = choices[rng.below(choices.size())];
      walk_edges.push_back(e);
      cur = edges[static_cast<std::size_t>(e)].to;
    }
  }
  Eigen::VectorXd err(c.d);
  for (Index epoch = 0; epoch < c.epochs; ++epoch) {
    poll_interrupt();
    for (Index e : walk_edges) {
      const Edge& ed = edges[static_cast<std::size_t>(e)];
      err = (q.col(ed.to) - q.col(ed.from)) - v.col(e);
      v.col(e) += c.eta_v * err;
      q.col(ed.to) -= c.eta_q * err;
    }
  }
  return Cml<T>(q.cast<T>(), v.cast<T>(), edges);
}

template Cml<c64> learn_cml<c64>(Index, const std::vector<Edge>&, const LearnConfig&);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template Cml<c128> learn_cml<c128>(Index, const std::vector<Edge>&, const LearnConfig&);
#endif

}  // namespace cmlarm

// The tables of factorize.hpp's settings: the names of its enums and one line per FactorizeConfig member.
// Adding a setting: its member (with its comment) in cmlarm/factorize.hpp, one line here, its range in
// check_config if it has one, and its attribute and keyword in _core.pyi (tests/core/test_stubs.py insists).
#pragma once

#include "settings.hpp"

#include "cmlarm/factorize.hpp"
#include "cmlarm/local_search.hpp"

namespace cmlarm::py_bind {

template <>
struct EnumNames<Method> {
  static constexpr const char* python_name = "METHODS";
  static constexpr std::array<EnumName<Method>, 3> names{
      {{Method::Resonator, "resonator"}, {Method::Hopfield, "hopfield"}, {Method::Exhaustive, "exhaustive"}}};
};
template <>
struct EnumNames<Order> {
  static constexpr const char* python_name = "ORDERS";
  static constexpr std::array<EnumName<Order>, 2> names{{{Order::Sequential, "sequential"}, {Order::Synchronous, "synchronous"}}};
};
template <>
struct EnumNames<Projection> {
  static constexpr const char* python_name = "PROJECTIONS";
  static constexpr std::array<EnumName<Projection>, 2> names{{{Projection::Adjoint, "adjoint"}, {Projection::Pinv, "pinv"}}};
};
template <>
struct EnumNames<Acceptance> {
  static constexpr const char* python_name = "ACCEPTANCES";
  static constexpr std::array<EnumName<Acceptance>, 2> names{{{Acceptance::Real, "real"}, {Acceptance::Magnitude, "magnitude"}}};
};

template <>
struct Settings<FactorizeConfig> {
  using C = FactorizeConfig;
  static constexpr const char* name = "FactorizeConfig";
  static constexpr const char* doc = "Factorizer settings; defaults are the paper's values.";
  static void check(const C& c) { check_config(c); }
  // In to_dict's order (records written by the lab embed it: append new settings at the end).
  static constexpr auto table = std::make_tuple(
      setting("method", &C::method, "'resonator' (Eq. 16), 'hopfield' (modern Hopfield, Eq. 19) or 'exhaustive' (the full scan, small arms)"),
      setting("order", &C::order, "Resonator updates: 'sequential' (each factor sees the others' newest estimates) or 'synchronous' (Eq. 16 as printed)"),
      setting("projection", &C::projection, "Resonator cleanup: 'pinv' (least-squares projection B B^+ u) or 'adjoint' (B B^H u, Eq. 16 as printed)"),
      setting("max_iterations", &C::max_iterations, "Iterations per initialization"),
      setting("check_every", &C::check_every, "Resonator: an initialization stops when its decoding has not changed for this many iterations"),
      setting("beta", &C::beta, "Hopfield: softmax inverse temperature on cosine similarities (after the annealing)"),
      setting("beta_start", &C::beta_start, "Hopfield: beta at the start of every initialization, annealed linearly to beta"),
      setting("anneal_iterations", &C::anneal_iterations, "Hopfield: iterations over which beta anneals from beta_start (0: beta throughout)"),
      setting("hopfield_converged", &C::hopfield_converged, "Hopfield: converged when every factor's best |sim| reaches it"),
      setting("max_inits", &C::max_inits, "Initializations per threshold; after that many failures the threshold drops"),
      setting("threshold", &C::threshold, "Acceptance threshold on sim(decoded product, p)"),
      setting("threshold_step", &C::threshold_step, "Drop of the threshold after max_inits failures"),
      setting("threshold_floor", &C::threshold_floor, "Lowest threshold tried; the search ends there"),
      setting("acceptance", &C::acceptance, "Similarity accepted: 'magnitude' (|p^H p_hat| / d) or 'real' (Re(p^H p_hat) / d)"),
      setting("randomize_probability", &C::randomize_probability, "Chance that a factor is re-drawn at a restart (at least one is)"),
      setting("seed", &C::seed, "Seeds the random restarts"),
      setting("trace", &C::trace, "Record per-iteration similarities of the initialization that gave the result"),
      setting("parallel", &C::parallel, "Initializations advanced together as one block (a round of GEMMs)"),
      setting("budget", &C::budget, "At most this many initializations in all, then the best configuration so far"),
      setting("deadline", &C::deadline, "Wall-clock limit in seconds, checked at every check of a round (None: none)").none_means_infinity(),
      setting("exhaustive_limit", &C::exhaustive_limit, "'exhaustive' refuses codebooks of more configurations than this"),
      setting("readout_every_iteration", &C::readout_every_iteration, "Decode every iteration and test each new decoding against the threshold at once"),
      setting("polish", &C::polish, "Pair ascent of the returned configuration: two factors at a time, while the similarity rises"),
      setting("polish_candidates", &C::polish_candidates, "Pair ascents in all: the best decoding's and next-best ones' that differ in 3 or more factors"),
      setting("decode_unbound", &C::decode_unbound, "Resonator: decode each factor from its unbound estimate, the product its cleanup computes anyway"),
      setting("ridge", &C::ridge, "Resonator with 'pinv': ridge lambda as a fraction of mean diag(B^H B) (0: the pseudo-inverse)"));
};

template <>
struct Settings<LocalSearchConfig> {
  using C = LocalSearchConfig;
  static constexpr const char* name = "LocalSearchConfig";
  static constexpr const char* doc = "Settings of the local factorization: its threshold, its reach and its budget.";
  static void check(const C& c) { check_config(c); }
  static constexpr auto table = std::make_tuple(
      setting("threshold", &C::threshold, "Acceptance threshold on the product's similarity with p"),
      setting("acceptance", &C::acceptance, "'magnitude' |p^H q| / (|p| |q|) or 'real' Re(p^H q) / (|p| |q|)"),
      setting("max_candidates", &C::max_candidates, "At most this many configurations scored in all"),
      setting("max_radius", &C::max_radius, "No neighbourhood beyond this many state steps"),
      setting("deadline", &C::deadline, "Wall-clock limit in seconds (None: none)").none_means_infinity(),
      setting("screen_first", &C::screen_first, "Ask accept before scoring a candidate (same accepted set; best among the accepted)"));
};

}  // namespace cmlarm::py_bind

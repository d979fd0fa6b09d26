// The table of cml.hpp's settings: one line per PlanConfig member (how to add one: see factorize_settings.hpp).
#pragma once

#include "settings.hpp"

#include "cmlarm/cml.hpp"

namespace cmlarm::py_bind {

template <>
struct Settings<PlanConfig> {
  using C = PlanConfig;
  static constexpr const char* name = "PlanConfig";
  static constexpr const char* doc = "Planner settings.";
  static void check(const C& c) { check_config(c); }
  static constexpr auto table = std::make_tuple(
      setting("max_steps", &C::max_steps, "Hard bound on the number of steps"),
      setting("cleanup_threshold", &C::cleanup_threshold, "Eq. 6 threshold for inputs and for each predicted state"),
      setting("keep_states", &C::keep_states, "Record the predicted state vectors in Plan.states"),
      setting("avoid_revisits", &C::avoid_revisits, "Prefer edges to nodes this plan has not visited, so that it can leave a local trap"));
};

}  // namespace cmlarm::py_bind

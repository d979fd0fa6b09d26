// The tables of the arm's and the controller's settings: Segment, ArmSpec (arm_spec.hpp), TrackConfig and
// ReachConfig (reach_config.hpp), one line per member.
#pragma once

#include "cml_settings.hpp"
#include "factorize_settings.hpp"
#include "settings.hpp"

#include "cmlarm/arm.hpp"
#include "cmlarm/reach_config.hpp"

namespace cmlarm::py_bind {

template <>
struct Settings<Segment> {
  using C = Segment;
  static constexpr const char* name = "Segment";
  static constexpr const char* doc = "One arm segment: length, m states, ring or linear range [start, start + span].";
  static void check(const C&) {}  // an Arm checks its segments
  static constexpr auto table = std::make_tuple(
      setting("length", &C::length, "Length of the segment"),
      setting("states", &C::states, "Angle states m: the nodes of the segment's CML").range(1, kMaxNodes),
      setting("ring", &C::ring, "Ring graph: angles start + 2 pi k / m (span ignored); else linear, m angles from start to start + span"),
      setting("start", &C::start, "First angle, in radians"),
      setting("span", &C::span, "Linear graph: the range of its angles, in radians (Eq. 25: pi or pi / 2)"),
      setting("bend", &C::bend, "A bent link: the fixed angle from the segment's joint frame to its vector, in radians"),
      setting("joint_start", &C::joint_start, "The joint's range relative to the previous segment's joint frame: its first angle, in radians"),
      setting("joint_span", &C::joint_span, "The joint's range: its width in radians (2 pi or more: no limit)"));
};

template <>
struct Settings<ArmSpec> {
  using C = ArmSpec;
  static constexpr const char* name = "ArmSpec";
  static constexpr const char* doc = "An arm: its segments, the shared FPE basis (d, seed, bandwidth), and its limits.";
  static void check(const C&) {}  // an Arm checks its spec
  static constexpr auto table = std::make_tuple(
      setting("segments", &C::segments, "The segments, from the base (1 to 12 of them)").also_positional(),
      setting("d", &C::d, "Dimension of the hypervectors").range(1, kMaxDim),
      setting("seed", &C::seed, "Seeds the shared FPE basis x, y"),
      setting("bandwidth", &C::bandwidth, "Bandwidth of the FPE basis"),
      setting("constrained", &C::constrained, "The physical limits of Sec. IV.B: no joint below the floor, no two segments crossing"),
      setting("name", &C::name, "Its name in records"));
};

template <>
struct Settings<TrackConfig> {
  using C = TrackConfig;
  static constexpr const char* name = "TrackConfig";
  static constexpr const char* doc = "The tracking tick's settings: its budget and how far it searches near the current configuration.";
  static void check(const C& c) { check_config(c); }
  static constexpr auto table = std::make_tuple(
      setting("deadline", &C::deadline, "Wall-clock budget of one tick in seconds (None: none)").none_means_infinity(),
      setting("max_candidates", &C::max_candidates, "The local search scores at most this many configurations"),
      setting("max_radius", &C::max_radius, "The local search looks at most this many state steps away"),
      setting("global_search", &C::global_search, "When nothing near is within the tolerance, run the global factorizer (warm)"));
};

template <>
struct Settings<ReachConfig> {
  using C = ReachConfig;
  static constexpr const char* name = "ReachConfig";
  static constexpr const char* doc = "Controller settings: the factorizer's and planner's, the tolerance, retries.";
  static void check(const C& c) { check_config(c); }
  static constexpr auto table = std::make_tuple(
      setting("factorize", &C::factorize, "The factorizer's settings, except its thresholds: the controller derives those from the tolerance"),
      setting("plan", &C::plan, "The planner's settings, for every segment's CML"),
      setting("tolerance", &C::tolerance, "The acceptable displacement of the end effector from the target"),
      setting("aim", &C::aim, "The first acceptance threshold is the similarity at aim * tolerance"),
      setting("retries", &C::retries, "Fresh factorizations when one lands beyond the tolerance; the closest wins"),
      setting("track", &C::track, "The tracking tick's budget and search (Controller.track)"),
      setting("min_change", &C::min_change, "Reach the accepted configuration within the tolerance that changes the arm least, then descend on the change"),
      setting("coarse", &C::coarse, "Coarse to fine (0: off; else > tolerance): factorize at this tolerance, then refine locally to the tolerance"),
      setting("detour_seconds", &C::detour_seconds, "Obstacles: the most seconds a reach searches the segments' product graph for a free path when no schedule of the plans is free (None: no limit)").none_means_infinity(),
      setting("detour_nodes", &C::detour_nodes, "Obstacles: the most configurations that search holds (reached or queued)"));
};

}  // namespace cmlarm::py_bind

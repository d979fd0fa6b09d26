// The controller's settings: the factorizer's and the planner's, the tolerance and how the factorizer's
// thresholds follow from it, the retries, and the tracking tick's.
#pragma once

#include "cmlarm/cml.hpp"
#include "cmlarm/factorize_config.hpp"
#include "cmlarm/track_config.hpp"

namespace cmlarm {

/// Controller settings.
struct ReachConfig {
  /// The factorizer's settings, except its thresholds: the controller derives those from the tolerance.
  FactorizeConfig factorize;
  PlanConfig plan;
  double tolerance = 0.1;  ///< the acceptable displacement (the paper's 0.1)
  /// The first acceptance threshold is the similarity at aim * tolerance (Arm::similarity_at); it
  /// relaxes in steps of factorize.threshold_step down to the similarity at the tolerance itself.
  double aim = 0.75;
  /// Fresh factorizations (new restart seeds) when one lands beyond the tolerance; the closest wins.
  Index retries = 2;
  /// The tracking tick's budget and search (Controller::track).
  TrackConfig track;
  /// A reach takes, among the configurations its factorizer accepted that end within the tolerance, the
  /// one that changes the arm least (fewest state steps; ties to the nearest), instead of the most similar,
  /// then descends on the change: neighbourhoods of radius 2 searched for one within the tolerance that
  /// changes the arm less, until none does.
  bool min_change = false;
  /// Coarse to fine (0: off; else > tolerance): the factorizer's thresholds follow from this looser
  /// tolerance (far fewer iterations at a tight tolerance), and a configuration it finds beyond the tolerance
  /// is refined by the tracking tick's local search around it (track.max_radius, track.max_candidates) to
  /// the nearest configuration within the tolerance; only when that finds none does the reach factorize at
  /// the tolerance itself, as without it.
  double coarse = 0.0;
  /// Obstacles (Controller::set_scene): when neither the plans in parallel nor one segment after another keep
  /// the arm clear, a reach searches the product of the segments' graphs for a free path (Controller::detour)
  /// for at most this many seconds (> 0) ...
  double detour_seconds = 1.0;
  /// ... and this many configurations held (reached or queued, >= 1: it bounds the search's memory); past
  /// either it is blocked, saying which.
  Index detour_nodes = 200000;
};

/// Throws unless the settings are usable: tolerance finite and > 0, aim in (0, 1], retries >= 0, coarse 0 or
/// finite and > tolerance, and
/// the factorizer's and planner's own checks.
void check_config(const ReachConfig& c);

}  // namespace cmlarm

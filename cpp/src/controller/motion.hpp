// The controller's motions (internal), shared by the reach (reach.hpp) and the tracking tick (track.hpp): the
// admissibility rule a goal meets, the motion check against the obstacles, the schedule of the segments' plans,
// and move_to, which plans every segment to a goal and, when no schedule is clear of the obstacles, goes round
// them (around.hpp, detour.hpp).
#pragma once

#include <string>
#include <vector>

#include "cmlarm/arm.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/reach_config.hpp"
#include "cmlarm/scene.hpp"

namespace cmlarm::detail {

/// What a motion is planned in: a controller's arm, its obstacles, where the arm stands and the controller's
/// settings. References into a controller whose lock the caller holds.
struct MotionContext {
  const Arm& arm;
  const Scene& scene;
  const std::vector<Index>& current;
  const ReachConfig& config;
};

/// The motion from the current configuration to a goal: each segment's plan and the schedule played.
struct Motion {
  std::vector<std::vector<Index>> segment_paths, trajectory;
  std::string schedule;
  std::string failure;  ///< why there is no motion ("" when there is one)
};

/// Configurations the factorizer may accept now: valid, every state reachable by its CML from where the segment
/// stands (a blocked state never), and with obstacles a pose clear of them. Empty when every one is.
Admissible admissible(const MotionContext& at);

/// Are the poses from configuration a (not included) to b (included) clear of the scene's obstacles? The angles
/// are sampled so that no point of the arm moves more than sample_step(link radius, reach) between two checks.
bool motion_free(const MotionContext& at, const std::vector<Index>& a, const std::vector<Index>& b);

/// A sequence of configurations played together, and its name ("parallel", "sequential 2 0 1", "none").
struct Schedule {
  std::vector<std::vector<Index>> trajectory;
  std::string name;
};

/// A schedule of the plans whose every configuration is valid (and, with obstacles, every motion between two of
/// them free): in parallel, else one segment after another in some order (every order up to 6 segments); an
/// empty trajectory when none is.
Schedule schedule(const MotionContext& at, const std::vector<std::vector<Index>>& paths);

struct AroundCache;  // around.hpp

/// How far move_to goes round obstacles when no schedule of the plans is clear: not at all, by the CMLs
/// (around(): a tick's), or by the CMLs and then the search (detour(): a reach's).
enum class Round { None, Cmls, CmlsAndSearch };

/// Plans every segment to goal and schedules the plans (failure set when a plan or a schedule fails); with
/// obstacles, a schedule that collides is replaced as `round` says. `alternative`: configurations the search
/// may end at instead of goal, when goal is walled off (detour.hpp). `cache`: around()'s, kept across a tick.
Motion move_to(const MotionContext& at, const std::vector<Index>& goal, Round round = Round::None,
               const Admissible& alternative = {}, AroundCache* cache = nullptr);

}  // namespace cmlarm::detail

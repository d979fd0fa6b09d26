// The controller's state (controller.hpp): its construction, where the arm stands and the scene it moves in. A
// reach's steps are in reach.cpp, a tick's in track.cpp.
#include "cmlarm/controller.hpp"

#include <algorithm>

#include "controller/motion.hpp"

namespace cmlarm {

FactorizeConfig reach_factorize_config(const Arm& arm, const ReachConfig& config) {
  check_config(config);
  FactorizeConfig fc = config.factorize;
  fc.threshold = arm.similarity_at(config.aim * config.tolerance, config.factorize.acceptance);
  fc.threshold_floor = std::min(fc.threshold, arm.similarity_at(config.tolerance, config.factorize.acceptance));
  return fc;
}

Controller::Controller(std::shared_ptr<Arm> arm, ReachConfig config, std::vector<Index> start)
    : arm_(std::move(arm)), config_(std::move(config)) {
  if (!arm_) fail("arm", "is null");
  factorize_config_ = reach_factorize_config(*arm_, config_);
  if (config_.coarse > 0) {
    ReachConfig loose = config_;
    loose.tolerance = config_.coarse;
    loose.coarse = 0;
    coarse_config_ = reach_factorize_config(*arm_, loose);
  }
  // The tracking tick's screen, computed here (about 7 ms at d = 1024) so that no tick pays for it.
  track_threshold_ = arm_->similarity_within(config_.tolerance, factorize_config_.acceptance);
  if (start.empty()) {  // rings: index 0 (stretched along +x); linear graphs: the middle of the range
    for (const auto& g : arm_->spec().segments) start.push_back(g.ring ? 0 : g.states / 2);
    const std::string why = arm_->violation(start);
    if (!why.empty()) fail("start", "is needed: the default start (index 0 of rings, the middle of ranges) is not valid: " + why);
  }
  set_current(start);
}

Controller::Controller(Arm arm, ReachConfig config, std::vector<Index> start)
    : Controller(std::make_shared<Arm>(std::move(arm)), std::move(config), std::move(start)) {}

std::vector<Index> Controller::current() const {
  const ReadLock lock(this, mutex_);
  return current_;
}

void Controller::set_current(const std::vector<Index>& indices) {
  const WriteLock lock(this, mutex_);
  arm_->check_indices(indices, "start");
  const std::string why = arm_->violation(indices);
  if (!why.empty()) fail("start", "is not a valid configuration: " + why);
  current_ = indices;
}

void Controller::set_scene(Scene scene) {
  const WriteLock lock(this, mutex_);
  if (!scene.empty() && !(scene.link_radius() > 0))
    fail("scene", "has obstacles and a link radius of " + show(scene.link_radius()) +
                      "; a controller needs links of some thickness (> 0) to check the motion between poses");
  for (std::size_t i = 0; i < scene.shapes().size(); ++i) {
    const Shape& s = scene.shapes()[i];
    if (s.kind == ShapeKind::Floor ? s.center.y() > 0 : point_distance(s, Eigen::Vector2d::Zero()) <= scene.link_radius())
      fail("scene", "obstacles[" + show(i) + "] contains the arm's base (" +
                        (s.kind == ShapeKind::Floor ? "a floor above it" : "within the link radius of it") + "): no pose is clear");
  }
  scene_ = std::move(scene);
}

Scene Controller::scene() const {
  const ReadLock lock(this, mutex_);
  return scene_;
}

bool Controller::free_motion(const std::vector<Index>& a, const std::vector<Index>& b) const {
  const ReadLock lock(this, mutex_);
  arm_->check_indices(a, "a");
  arm_->check_indices(b, "b");
  return scene_.empty() || detail::motion_free(detail::MotionContext{*arm_, scene_, current_, config_}, a, b);
}

}  // namespace cmlarm

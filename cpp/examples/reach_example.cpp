// A minimal controller that embeds cmlarm through find_package(cmlarm): the paper's default arm
// reaches a target. Usage: reach_example [X Y [SEED]]. Prints the configuration on one line
// ("indices i j k"), then a summary; tests/arm/test_arm.py checks that Python gives the same configuration.
#include <cstdio>
#include <cstdlib>

#include "cmlarm/controller.hpp"

int main(int argc, char** argv) {
  const double x = argc > 2 ? std::atof(argv[1]) : 1.5;
  const double y = argc > 2 ? std::atof(argv[2]) : 1.2;
  const unsigned long seed = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 0;
  cmlarm::ArmSpec spec = cmlarm::preset("paper");
  spec.seed = seed;
  cmlarm::ReachConfig config;
  config.factorize.seed = seed;
  cmlarm::Controller controller(cmlarm::Arm(spec), config);
  const cmlarm::ReachResult r = controller.reach(Eigen::Vector2d(x, y));
  std::printf("indices");
  for (auto i : r.indices) std::printf(" %ld", static_cast<long>(i));
  std::printf("\nstatus %s, end effector (%.4f, %.4f), displacement %.4f, %zu steps, %ld initializations\n",
              cmlarm::to_string(r.status), r.end_effector.x(), r.end_effector.y(), r.displacement, r.trajectory.size() - 1,
              static_cast<long>(r.factorization.inits));
  return r.success ? 0 : 1;
}

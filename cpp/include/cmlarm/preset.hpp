// The paper's arm configurations by name.
#pragma once

#include <string>
#include <vector>

#include "cmlarm/arm_spec.hpp"

namespace cmlarm {

/// The paper's configurations: "paper" (m = [19, 23, 29], unit rings, the default), "uniform29"
/// (m = [29, 29, 29]), "constrained" (linear graphs, lengths 1, 1, 0.5, Eq. 25 ranges, floor and
/// self-crossing limits); "ring<N>" (N = 1..12) an unconstrained arm of N unit ring segments with
/// prime state counts (19, 23, 29, 31, 37, ...).
ArmSpec preset(const std::string& name);
std::vector<std::string> preset_names();

}  // namespace cmlarm

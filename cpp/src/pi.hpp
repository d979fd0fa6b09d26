// pi, for the geometry of the arm (internal).
#pragma once

namespace cmlarm {

constexpr double kPi = 3.141592653589793238462643383279;

}  // namespace cmlarm

// pi and 2 pi, for angles (internal).
#pragma once

namespace cmlarm {

constexpr double kPi = 3.141592653589793238462643383279;
constexpr double kTwoPi = 6.283185307179586476925286766559;

}  // namespace cmlarm

#include "cmlarm/preset.hpp"

#include "common/pi.hpp"

namespace cmlarm {

namespace {

Segment linear(double length, Index m, double start, double span) {
  Segment s;
  s.length = length;
  s.states = m;
  s.ring = false;
  s.start = start;
  s.span = span;
  return s;
}
}  // namespace

std::vector<std::string> preset_names() { return {"paper", "uniform29", "constrained", "ring<N>"}; }

ArmSpec preset(const std::string& name) {
  ArmSpec s;
  s.name = name;
  if (name == "paper" || name == "uniform29") {
    const std::vector<Index> ms = name == "paper" ? std::vector<Index>{19, 23, 29} : std::vector<Index>{29, 29, 29};
    for (Index m : ms) {
      Segment g;
      g.states = m;
      s.segments.push_back(g);
    }
    return s;
  }
  if (name == "constrained") {
    s.constrained = true;
    s.segments = {linear(1.0, 19, 0.0, kPi), linear(1.0, 23, 1.5 * kPi, kPi), linear(0.5, 29, 15.0 * kPi / 8.0, kPi / 2.0)};
    return s;
  }
  if (name.rfind("ring", 0) == 0 && name.size() > 4) {
    const std::string digits = name.substr(4);
    if (digits.find_first_not_of("0123456789") == std::string::npos && digits.size() < 4) {
      const int n = std::stoi(digits);
      if (n >= 1 && n <= 12) {
        const Index primes[] = {19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67};
        for (int k = 0; k < n; ++k) {
          Segment g;
          g.states = primes[k];
          s.segments.push_back(g);
        }
        return s;
      }
    }
  }
  fail("preset", "is '" + name + "'; known presets: paper, uniform29, constrained, ring<N> (N = 1..12)");
}

}  // namespace cmlarm

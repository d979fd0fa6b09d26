// A minimal controller that embeds cmlarm through find_package(cmlarm).
// For now it encodes a target point and prints its similarity to nearby points.
#include <cstdio>

#include "cmlarm/fpe.hpp"

int main() {
  const cmlarm::Encoder enc(1024, 2, 0);
  const Eigen::Vector2d target(1.5, 1.2);
  const cmlarm::Vector<cmlarm::c64> p = enc.encode_point<cmlarm::c64>(target);
  std::printf("target (%.2f, %.2f), d = %ld\n", target.x(), target.y(), static_cast<long>(enc.dim()));
  for (double dx : {0.0, 0.1, 0.5}) {
    const Eigen::Vector2d q = target + Eigen::Vector2d(dx, 0.0);
    const double s = cmlarm::similarity<cmlarm::c64>(p, enc.encode_point<cmlarm::c64>(q));
    std::printf("dx = %.2f  similarity = %.4f  expected = %.4f\n", dx, s, enc.kernel(Eigen::Vector2d(dx, 0.0)));
    if (dx == 0.0 && s < 0.999) return 1;
  }
  return 0;
}

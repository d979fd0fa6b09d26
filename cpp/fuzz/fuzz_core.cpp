// libFuzzer target over the core's entry points (factorize, encode, plan, reach, and reaches and ticks among
// obstacles with the 3D base's split): the bytes choose sizes, seeds and settings and supply
// raw doubles (NaN, infinities, denormals and huge values included) for targets, points and angles.
// A call may refuse its input with std::invalid_argument (a named, documented error); anything else, a
// crash, a sanitizer report or a non-finite result where one must be finite, is a bug.
//   clang++ -fsanitize=fuzzer,address,undefined ... (scripts/run-fuzz.sh builds and runs it)
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "cmlarm/arm.hpp"
#include "cmlarm/cml.hpp"
#include "cmlarm/controller.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"
#include "cmlarm/rotating_base.hpp"
#include "cmlarm/scene.hpp"
#include "cmlarm/scene3d.hpp"

using namespace cmlarm;

namespace {

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  double real() {
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits |= static_cast<std::uint64_t>(byte()) << (8 * k);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  Index small(Index lo, Index hi) { return lo + static_cast<Index>(byte()) % (hi - lo + 1); }
};

void check(bool ok) {
  if (!ok) std::abort();  // an invariant broken: libFuzzer reports the input
}

void fuzz_factorize(Bytes& b) {
  const Index d = b.small(4, 48), n = b.small(1, 3);
  std::vector<Matrix<c64>> books;
  for (Index k = 0; k < n; ++k) books.push_back(random_phasors<c64>(d, b.small(1, 9), static_cast<std::uint64_t>(b.byte())));
  const Codebooks<c64> cb(books);
  Vector<c64> p(d);
  const bool raw = b.byte() & 1;
  std::vector<Index> truth;
  for (Index k = 0; k < n; ++k) truth.push_back(b.small(0, 255) % cb.size(k));
  p = cb.product(truth);
  if (raw)
    for (Index i = 0; i < d; ++i) p(i) = c64(static_cast<float>(b.real()), static_cast<float>(b.real()));
  FactorizeConfig c;
  c.method = static_cast<Method>(b.small(0, 2));
  c.order = static_cast<Order>(b.small(0, 1));
  c.max_iterations = b.small(1, 30);
  c.max_inits = b.small(1, 4);
  c.parallel = b.small(1, 9);
  c.threshold = 0.5 + 0.5 * static_cast<double>(b.byte()) / 255.0;
  c.threshold_floor = c.threshold * (0.5 + 0.5 * static_cast<double>(b.byte()) / 255.0);
  c.seed = b.byte();
  try {
    const auto r = factorize<c64>(cb, p, c);
    check(std::isfinite(r.similarity));
    if (!r.indices.empty())
      for (Index k = 0; k < n; ++k) check(r.indices[static_cast<std::size_t>(k)] >= 0 && r.indices[static_cast<std::size_t>(k)] < cb.size(k));
    const auto e = exhaustive_search<c64>(cb, p);
    check(std::isfinite(e.similarity));
  } catch (const std::invalid_argument&) {
  }
}

void fuzz_encode_and_plan(Bytes& b) {
  try {
    const Encoder enc(b.small(1, 64), 2, b.byte(), std::ldexp(1.0, static_cast<int>(b.small(0, 40)) - 20));
    Eigen::MatrixXd pts(2, 2);
    for (Index i = 0; i < 4; ++i) pts(i % 2, i / 2) = b.real();
    const auto q = enc.encode<c64>(pts);
    check(q.allFinite());
  } catch (const std::invalid_argument&) {
  }
  try {
    const Encoder enc(b.small(8, 64), 2, b.byte());
    auto cml = ring_cml<c64>(enc, b.small(1, 40), std::ldexp(1.0, static_cast<int>(b.small(0, 12)) - 6));
    if (b.byte() & 1) cml.block_node(b.small(0, 255) % cml.num_nodes());
    const auto plan = cml.plan(b.small(0, 255) % cml.num_nodes(), b.small(0, 255) % cml.num_nodes());
    for (std::size_t j = 1; j < plan.nodes.size(); ++j) check(!cml.node_blocked(plan.nodes[j]));
  } catch (const std::invalid_argument&) {
  }
}

/// 1 to 3 segments of fuzzed lengths and states; with `lines`, some of them linear over a fuzzed range.
ArmSpec fuzz_arm(Bytes& b, bool lines) {
  ArmSpec spec;
  for (Index k = b.small(1, 3); k > 0; --k) {
    Segment s;
    s.length = 0.25 + static_cast<double>(b.byte()) / 64.0;
    s.states = b.small(2, 24);
    s.ring = !lines || (b.byte() & 1);
    if (!s.ring) s.start = b.real(), s.span = 0.1 + static_cast<double>(b.byte()) / 64.0;
    spec.segments.push_back(s);
  }
  return spec;
}

void fuzz_reach(Bytes& b) {
  try {
    ArmSpec spec = fuzz_arm(b, true);
    spec.d = 64;
    spec.seed = b.byte();
    spec.constrained = b.byte() & 1;
    ReachConfig rc;
    rc.retries = 0;
    Controller ctl(Arm(spec), rc);
    const Eigen::Vector2d t(b.real(), b.real());
    const auto r = ctl.reach(t);
    check(std::isfinite(r.displacement) && !r.trajectory.empty() && r.trajectory.front() == r.start &&
          r.trajectory.back() == r.indices);
    if (spec.constrained)
      for (const auto& pose : r.trajectory) check(ctl.arm().valid(pose));
  } catch (const std::invalid_argument&) {
  }
}

/// A size from a byte: 2^-20 .. 2^4 (a link radius of 1e-6 included: it once asked for 10^6 checks a motion).
double fuzz_size(Bytes& b) { return std::ldexp(1.0 + static_cast<double>(b.byte()) / 256.0, static_cast<int>(b.small(0, 24)) - 20); }

/// Reaches and ticks of a small arm among fuzzed circles, boxes and floors: every pose played is clear.
void fuzz_scene(Bytes& b) {
  try {
    ArmSpec spec = fuzz_arm(b, false);
    spec.d = 64;
    spec.seed = b.byte();
    std::vector<Shape> shapes;
    for (Index i = b.small(1, 3); i > 0; --i) {
      Shape s;
      s.kind = static_cast<ShapeKind>(b.small(0, 2));
      s.center = (b.byte() & 1) ? Eigen::Vector2d(b.real(), b.real())
                                : Eigen::Vector2d(static_cast<double>(b.byte()) / 32.0 - 4.0, static_cast<double>(b.byte()) / 32.0 - 4.0);
      if (s.kind == ShapeKind::Floor) s.center.x() = 0.0;
      s.radius = fuzz_size(b);
      s.size = Eigen::Vector2d(fuzz_size(b), fuzz_size(b));
      s.angle = b.real();
      shapes.push_back(s);
    }
    ReachConfig rc;
    rc.retries = 0;
    rc.detour_seconds = 0.2;
    rc.detour_nodes = 2000;
    Controller ctl(Arm(spec), rc);
    ctl.set_scene(Scene((b.byte() & 1) ? b.real() : fuzz_size(b), shapes));
    const Scene scene = ctl.scene();
    for (int tick = 0; tick < 2; ++tick) {
      const Eigen::Vector2d t(b.real(), b.real());
      const bool start_free = scene.free(ctl.arm().joints(ctl.current()));
      const auto clear = [&](const auto& r) {
        check(std::isfinite(r.displacement));
        // every pose clear, the start's only when it was: a scene laid over the arm where it stands is the
        // caller's (Controller::set_scene takes it; the command line refuses it), and the motion leaves it
        for (std::size_t k = 0; k < r.trajectory.size(); ++k)
          if (k > 0 || start_free) check(scene.free(ctl.arm().joints(r.trajectory[k])));
      };
      if (b.byte() & 1) clear(ctl.reach(t));
      else clear(ctl.track(t, 0.01));
    }
  } catch (const std::invalid_argument&) {
  }
  try {  // the 3D split of a raw target by a fuzzed base: finite, or a named refusal
    RotatingBase base;
    base.origin = Eigen::Vector3d(b.real(), b.real(), b.real());
    base.offset = (b.byte() & 1) ? b.real() : fuzz_size(b);
    check_base(base);
    const BaseSplit sp = base_split(base, Eigen::Vector3d(b.real(), b.real(), b.real()));
    check(std::isfinite(sp.rho) && std::isfinite(sp.height));
    for (const BaseAim& a : sp.aims) check(std::isfinite(a.angle) && a.point.allFinite());
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b{data, size};
  switch (b.byte() % 4) {
    case 0: fuzz_factorize(b); break;
    case 1: fuzz_encode_and_plan(b); break;
    case 2: fuzz_reach(b); break;
    default: fuzz_scene(b); break;
  }
  return 0;
}

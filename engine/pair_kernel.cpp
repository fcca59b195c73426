// The SIMD pair pass (pair_kernel.hpp), compiled once per Highway target by
// foreach_target.h and dispatched at run time. The contact law is pair_force.hpp's,
// operation for operation: change one, change both (tests/unit/test_pair_kernel.cpp
// holds them to the same bits).
#include "engine/pair_kernel.hpp"

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "engine/pair_kernel.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace hopper {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Touching pairs waiting for the law, compacted: slot and grains. (Highway 1.0.3's Compress
// copies its index table onto the stack at every call on AVX2, 7 `rep movsq` per vector:
// three times slower than the scalar pass; so the compaction walks the mask's bits, and the
// law gathers the positions again, which stay in L1.)
constexpr std::size_t kCompact = 256;
struct Compacted {
  HWY_ALIGN std::int64_t k[kCompact], a[kCompact], b[kCompact];
};

// The law over the first whole vectors of `c` (pair_force_one from the contact on); the
// remainder (fewer than a vector) moves to the front. Returns its count.
template <bool Friction>
std::size_t run_law(const PairArrays& p, const PairMaterial& m, double dt, Compacted& c, std::size_t nc) {
  const hn::ScalableTag<double> d;
  const hn::RebindToSigned<decltype(d)> di;
  const std::size_t n = hn::Lanes(d);
  const auto zero = hn::Zero(d), one = hn::Set(d, 1.0);
  const auto two_e = hn::Set(d, 2.0 * m.e_star), two_thirds = hn::Set(d, 2.0 / 3.0);
  const auto damp = hn::Set(d, m.damp), st_modulus = hn::Set(d, m.st_modulus), mu = hn::Set(d, m.mu);
  const auto vdt = hn::Set(d, dt);
  std::size_t e = 0;
  for (; e + n <= nc; e += n) {
    const auto kk = hn::Load(di, c.k + e), ia = hn::Load(di, c.a + e), ib = hn::Load(di, c.b + e);
    const auto ra = hn::GatherIndex(d, p.radius, ia), rb = hn::GatherIndex(d, p.radius, ib);
    const auto dx = hn::Sub(hn::GatherIndex(d, p.x, ia), hn::GatherIndex(d, p.x, ib));
    const auto dy = hn::Sub(hn::GatherIndex(d, p.y, ia), hn::GatherIndex(d, p.y, ib));
    const auto rs = hn::Add(ra, rb);
    const auto d2 = hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy));
    const auto dist = hn::Sqrt(d2), inv_d = hn::Div(one, dist);
    const auto nx = hn::Mul(dx, inv_d), ny = hn::Mul(dy, inv_d);
    const auto dvx = hn::Sub(hn::GatherIndex(d, p.vx, ia), hn::GatherIndex(d, p.vx, ib));
    const auto dvy = hn::Sub(hn::GatherIndex(d, p.vy, ia), hn::GatherIndex(d, p.vy, ib));
    const auto delta_n = hn::Sub(rs, dist);
    const auto v_n = hn::Neg(hn::Add(hn::Mul(dvx, nx), hn::Mul(dvy, ny)));
    const auto r_eff = hn::Div(hn::Mul(ra, rb), rs);
    const auto m_eff =
        hn::Div(one, hn::Add(hn::GatherIndex(d, p.inv_mass, ia), hn::GatherIndex(d, p.inv_mass, ib)));
    // contact_law.hpp, hertz_mindlin
    const auto sqrt_rd = hn::Sqrt(hn::Mul(r_eff, delta_n));
    const auto s_n = hn::Mul(two_e, sqrt_rd);
    auto f_n = hn::Add(hn::Mul(hn::Mul(two_thirds, s_n), delta_n),
                       hn::Mul(hn::Mul(damp, hn::Sqrt(hn::Mul(s_n, m_eff))), v_n));
    if (m.clamp_attractive) f_n = hn::IfThenZeroElse(hn::Lt(f_n, zero), f_n);
    auto f_t = zero;
    if constexpr (Friction) {
      const auto spin_a = hn::Mul(hn::GatherIndex(d, p.omega, ia), ra);
      const auto spin_b = hn::Mul(hn::GatherIndex(d, p.omega, ib), rb);
      const auto v_t = hn::Add(hn::Add(hn::Sub(hn::Mul(dvx, ny), hn::Mul(dvy, nx)), spin_a), spin_b);
      auto xi = hn::Add(hn::GatherIndex(d, p.xi, kk), hn::Mul(v_t, vdt));
      const auto s_t = hn::Mul(st_modulus, sqrt_rd);
      const auto damp_t = hn::Mul(damp, hn::Sqrt(hn::Mul(s_t, m_eff)));
      f_t = hn::Sub(hn::Mul(hn::Neg(s_t), xi), hn::Mul(damp_t, v_t));
      const auto cap = hn::Mul(mu, hn::IfThenElseZero(hn::Gt(f_n, zero), f_n));
      const auto slip = hn::Gt(hn::Abs(f_t), cap);
      const auto f_cap = hn::CopySign(cap, f_t);
      const auto xi_cap =
          hn::IfThenElseZero(hn::Gt(s_t, zero), hn::Div(hn::Neg(hn::Add(f_cap, hn::Mul(damp_t, v_t))), s_t));
      f_t = hn::IfThenElse(slip, f_cap, f_t);
      xi = hn::IfThenElse(slip, xi_cap, xi);
      hn::ScatterIndex(xi, d, p.xi, kk);
    }
    // contact_kinematics.hpp, force_xy
    hn::ScatterIndex(hn::Add(hn::Mul(f_n, nx), hn::Mul(f_t, ny)), d, p.fx, kk);
    hn::ScatterIndex(hn::Sub(hn::Mul(f_n, ny), hn::Mul(f_t, nx)), d, p.fy, kk);
    hn::ScatterIndex(f_t, d, p.ft, kk);
  }
  const std::size_t rest = nc - e;
  for (std::size_t q = 0; q < rest; ++q) c.k[q] = c.k[e + q], c.a[q] = c.a[e + q], c.b[q] = c.b[e + q];
  return rest;
}

template <bool Friction>
void pass(const PairArrays& p, const PairMaterial& m, double dt, std::size_t k0, std::size_t k1) {
  const hn::ScalableTag<double> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::Rebind<std::int32_t, decltype(d)> d32;
  const std::size_t n = hn::Lanes(d);
  const auto zero = hn::Zero(d);
  Compacted c;
  std::size_t nc = 0, k = k0;
  for (; k + n <= k1; k += n) {
    // Grain indices are below 2^31 (ids are uint32 and a state file holds far fewer).
    const auto ia = hn::PromoteTo(di, hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(p.i + k)));
    const auto ib = hn::PromoteTo(di, hn::LoadU(d32, reinterpret_cast<const std::int32_t*>(p.j + k)));
    const auto ra = hn::GatherIndex(d, p.radius, ia), rb = hn::GatherIndex(d, p.radius, ib);
    const auto dx = hn::Sub(hn::GatherIndex(d, p.x, ia), hn::GatherIndex(d, p.x, ib));
    const auto dy = hn::Sub(hn::GatherIndex(d, p.y, ia), hn::GatherIndex(d, p.y, ib));
    const auto rs = hn::Add(ra, rb);
    const auto d2 = hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy));
    const auto touch = hn::Not(hn::Ge(d2, hn::Mul(rs, rs)));  // as pair_force_one's test, NaN included
    // Apart: zero; touching: overwritten by run_law, always after this store.
    hn::StoreU(zero, d, p.fx + k), hn::StoreU(zero, d, p.fy + k), hn::StoreU(zero, d, p.ft + k);
    hn::StoreU(hn::IfThenElseZero(touch, hn::LoadU(d, p.xi + k)), d, p.xi + k);
    std::uint8_t bits[8] = {};
    hn::StoreMaskBits(d, touch, bits);
    for (unsigned m = bits[0]; m != 0; m &= m - 1) {
      const std::size_t q = k + std::size_t(__builtin_ctz(m));
      c.k[nc] = std::int64_t(q), c.a[nc] = p.i[q], c.b[nc] = p.j[q], ++nc;
    }
    if (nc + n > kCompact) nc = run_law<Friction>(p, m, dt, c, nc);
  }
  nc = run_law<Friction>(p, m, dt, c, nc);
  for (std::size_t q = 0; q < nc; ++q) pair_force_one<Friction>(p, m, dt, std::size_t(c.k[q]));
  for (; k < k1; ++k) pair_force_one<Friction>(p, m, dt, k);
}

void pass_friction(const PairArrays& p, const PairMaterial& m, double dt, std::size_t k0, std::size_t k1) {
  pass<true>(p, m, dt, k0, k1);
}
void pass_frictionless(const PairArrays& p, const PairMaterial& m, double dt, std::size_t k0, std::size_t k1) {
  pass<false>(p, m, dt, k0, k1);
}
std::int64_t compiled_target() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace hopper
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace hopper {
HWY_EXPORT(pass_friction);
HWY_EXPORT(pass_frictionless);
HWY_EXPORT(compiled_target);

namespace {
std::atomic<bool> g_scalar{false};

struct NamedTarget {
  const char* name;
  std::int64_t bit;
};
constexpr NamedTarget kTargets[] = {{"avx512", HWY_AVX3}, {"avx2", HWY_AVX2},     {"sse4", HWY_SSE4},
                                    {"ssse3", HWY_SSSE3}, {"emu128", HWY_EMU128}};

std::int64_t runnable_targets() {  // compiled here and supported by this CPU (the real one, not a mock)
  hwy::SetSupportedTargetsForTest(0);
  return hwy::SupportedTargets() & HWY_TARGETS;
}
}  // namespace

void pair_pass(const PairArrays& p, const PairMaterial& mat, double dt, bool friction, std::size_t k0,
               std::size_t k1) {
  if (g_scalar.load(std::memory_order_relaxed)) {
    if (friction)
      for (std::size_t k = k0; k < k1; ++k) pair_force_one<true>(p, mat, dt, k);
    else
      for (std::size_t k = k0; k < k1; ++k) pair_force_one<false>(p, mat, dt, k);
  } else if (friction) {
    HWY_DYNAMIC_DISPATCH(pass_friction)(p, mat, dt, k0, k1);
  } else {
    HWY_DYNAMIC_DISPATCH(pass_frictionless)(p, mat, dt, k0, k1);
  }
}

std::string simd_target() {
  if (g_scalar.load()) return "scalar";
  const std::int64_t t = HWY_DYNAMIC_DISPATCH(compiled_target)();
  for (const auto& nt : kTargets)
    if (nt.bit == t) return nt.name;
  return hwy::TargetName(t);
}

std::vector<std::string> simd_targets_available() {
  const std::int64_t can = runnable_targets();
  const std::string now = simd_target();  // restore the choice after reading the real CPU
  std::vector<std::string> out;
  for (const auto& nt : kTargets)
    if (can & nt.bit) out.push_back(nt.name);
  out.push_back("scalar");
  select_simd_target(now);
  return out;
}

void select_simd_target(std::string_view name) {
  const std::int64_t can = runnable_targets();  // also drops any earlier mock: "auto" is the CPU's best
  if (name == "auto") {
    g_scalar = false;
    return;
  }
  if (name == "scalar") {
    g_scalar = true;
    return;
  }
  for (const auto& nt : kTargets) {
    if (name != nt.name) continue;
    if (!(can & nt.bit)) break;
    g_scalar = false;
    hwy::SetSupportedTargetsForTest(nt.bit);  // the dispatch tables re-choose at their next call
    return;
  }
  std::string list = "auto";
  for (const auto& nt : kTargets)
    if (can & nt.bit) list += std::string(", ") + nt.name;
  throw std::invalid_argument("HOPPER_SIMD=" + std::string(name) + ": not a SIMD target this binary and CPU run (" +
                              list + ", scalar)");
}

void select_simd_target_from_env() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* v = std::getenv("HOPPER_SIMD");
    if (v && *v) select_simd_target(v);
  });
}

}  // namespace hopper
#endif  // HWY_ONCE

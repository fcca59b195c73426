#include "annulus_area.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>

namespace hopper {
namespace {

constexpr double pi = std::numbers::pi;

// The disk seen from the annulus centre c (coordinates relative to c).
struct DiskFromCentre {
  double a, b;  // disk centre - c
  double r;
  double half_r2;
  double half_in2, half_out2;  // r_in^2 / 2, r_out^2 / 2
  double r_in, r_out;
  bool centre_inside;  // c strictly inside the disk
};

// The ray from c at angle theta, direction u = (cos, sin), normal w = (-sin, cos). With
// t = (a, b).u and e = -(a, b).w (signed distance of the disk centre from the ray's line), the
// line meets the rim at rho = t -+ h, h = sqrt(r^2 - e^2), at rim points q = -+h u + e w
// relative to the disk centre.
struct RayChord {
  double t, e, h;
};

RayChord ray_chord(const DiskFromCentre& g, double theta) {
  const double cs = std::cos(theta), sn = std::sin(theta);
  const double e = g.a * sn - g.b * cs;
  const double h2 = (g.r - e) * (g.r + e);
  return {g.a * cs + g.b * sn, e, h2 > 0 ? std::sqrt(h2) : 0.0};
}

// At one ray: the primitive G(beta) = r^2 beta / 2 + cross((a, b), q(beta)) / 2 of
// 1/2 (x dy - y dx) along the rim, at the far (rho_+) and near (rho_-) rim points;
// cross((a, b), -+h u + e w) = e t -+ h e. beta is the rim angle, written as
// theta + atan2(e, h) (far) and theta + pi - atan2(e, h) (near) so that it is continuous in
// theta along each branch (no unwrapping). Just past a tangent ray (|e| >= r, h = 0: where a
// rounded range end may land) the same formula goes on with dG/dtheta = (r^2 + t^2 - e^2) / 2
// = rho^2 / 2 at the tangent ray, so a step end off by rounding costs only a rounding-sized
// area, also when the step's other end term is a constant-radius arc (not so if G were held
// at the tangent point).
struct RayPoint {
  double theta, g_far, g_near;
};

RayPoint ray_point(const DiskFromCentre& g, double theta) {
  const RayChord c = ray_chord(g, theta);
  const double alpha = std::atan2(c.e, c.h);
  return {theta, g.half_r2 * (theta + alpha) + 0.5 * (c.e * c.t + c.h * c.e),
          g.half_r2 * (theta + pi - alpha) + 0.5 * (c.e * c.t - c.h * c.e)};
}

// Which piece of [r_in, r_out] the chord's ends are in (0 below r_in, 1 inside, 2 above r_out)
// on a step free of crossings. A crossing-free step can still hold a point where the rim
// touches a circle (a tangent disk, always at the step's middle when the crossings around it
// are symmetric): there the test is a tie at rounding level. So when the middle is within a
// hair of a circle, the quarter points are tested too and each comparison is decided by the
// sample farthest from its circle.
struct Pieces {
  bool hit;
  int far, near;
};

Pieces pieces_on_step(const DiskFromCentre& g, double theta_a, double theta_b) {
  const RayChord mid = ray_chord(g, 0.5 * (theta_a + theta_b));
  if (!(mid.h > 0 && mid.t + mid.h > 0)) return {false, 0, 0};
  double m[4] = {mid.t + mid.h - g.r_in, mid.t + mid.h - g.r_out, mid.t - mid.h - g.r_in, mid.t - mid.h - g.r_out};
  const double hair = 1e-7 * (g.r + g.r_out);
  if (std::min({std::abs(m[0]), std::abs(m[1]), std::abs(m[2]), std::abs(m[3])}) < hair) {
    for (const double f : {0.25, 0.75}) {
      const RayChord c = ray_chord(g, theta_a + f * (theta_b - theta_a));
      const double s[4] = {c.t + c.h - g.r_in, c.t + c.h - g.r_out, c.t - c.h - g.r_in, c.t - c.h - g.r_out};
      for (int i = 0; i < 4; ++i)
        if (std::abs(s[i]) > std::abs(m[i])) m[i] = s[i];
    }
  }
  auto piece = [](double above_in, double above_out) { return above_in <= 0 ? 0 : (above_out >= 0 ? 2 : 1); };
  // With c inside the disk the near end is behind c (rho_- < 0 <= r_in) on every ray; with c
  // on the rim it is c itself on half the rays, where rounding may put it at +0.
  return {true, piece(m[0], m[1]), g.centre_inside ? 0 : piece(m[2], m[3])};
}

// Integrates 1/2 (clamp(rho_+)^2 - clamp(rho_-)^2) dtheta from ray to ray; each step must not
// cross a breakpoint (a tangent ray or a rim-circle crossing), so that each clamped end
// follows one closed form on the whole step.
class Sweep {
 public:
  Sweep(const DiskFromCentre& g, double theta) : g_(g), prev_(ray_point(g, theta)) {}

  double advance(double theta) {
    if (!(theta > prev_.theta)) return 0.0;
    const RayPoint cur = ray_point(g_, theta);
    const double dtheta = theta - prev_.theta;
    const Pieces p = pieces_on_step(g_, prev_.theta, theta);
    auto term = [&](int piece, double g0, double g1) {
      return piece == 0 ? g_.half_in2 * dtheta : piece == 2 ? g_.half_out2 * dtheta : g1 - g0;
    };
    const double area =
        p.hit && p.far > 0 ? term(p.far, prev_.g_far, cur.g_far) - term(p.near, prev_.g_near, cur.g_near) : 0.0;
    prev_ = cur;
    return area;
  }

 private:
  const DiskFromCentre& g_;
  RayPoint prev_;
};

// The disk relative to c, with its polar position.
struct Setup {
  DiskFromCentre g;
  double d, psi;  // polar position of the disk centre about c; psi within pi of the range's middle
};

bool far_from_annulus(double a, double b, double r, double r_in, double r_out) {
  if (b <= -r) return true;  // below the baseline
  const double d2 = a * a + b * b;
  if (d2 >= (r_out + r) * (r_out + r)) return true;
  return r < r_in && d2 <= (r_in - r) * (r_in - r);  // inside the hole
}

Setup make_setup(double a, double b, double r, double r_in, double r_out, double theta_mid) {
  const double d = std::hypot(a, b);
  Setup s{{a, b, r, 0.5 * r * r, 0.5 * r_in * r_in, 0.5 * r_out * r_out, r_in, r_out, d < r}, d, std::atan2(b, a)};
  if (s.psi < theta_mid - pi) s.psi += 2 * pi;
  if (s.psi >= theta_mid + pi) s.psi -= 2 * pi;
  return s;
}

// The disk's angular range about c clipped to [theta0, theta1]; false when empty. `unclipped`:
// the disk's whole range lies in [theta0, theta1].
bool angular_range(const Setup& s, double theta0, double theta1, double& lo, double& hi, bool& unclipped) {
  lo = theta0, hi = theta1, unclipped = false;
  if (s.d >= s.g.r) {  // c not inside the disk: the tangent rays bound it (half-width <= pi/2)
    const double half = std::asin(std::min(1.0, s.g.r / s.d));
    unclipped = s.psi - half >= theta0 && s.psi + half <= theta1;
    lo = std::max(lo, s.psi - half), hi = std::min(hi, s.psi + half);
  }
  return hi > lo;
}

// The steps' breakpoints in (lo, hi), sorted; returns the count: the angles where the rim
// crosses the inner or outer circle and, with c inside or on the disk, the two rays
// perpendicular to the line of centres. Those are no kinks while c is strictly inside, but
// with c on the rim they part the rays whose far end is c itself (rho_+ = 0, a tie with
// r_in = 0 at rounding level) from the others.
int breakpoints(const Setup& s, double lo, double hi, double theta_mid, double out[6]) {
  int n = 0;
  auto add = [&](double th) {
    if (th < theta_mid - pi) th += 2 * pi;
    if (th >= theta_mid + pi) th -= 2 * pi;
    if (th > lo && th < hi) out[n++] = th;
  };
  if (s.d <= s.g.r) add(s.psi - 0.5 * pi), add(s.psi + 0.5 * pi);
  if (s.d > 0) {  // concentric: the rim never crosses a circle of another radius
    for (const double rho : {s.g.r_in, s.g.r_out}) {
      if (rho <= 0) continue;
      // Law of cosines in the triangle (c, disk centre, crossing point).
      const double k = ((rho - s.g.r) * (rho + s.g.r) + s.d * s.d) / (2 * rho * s.d);
      if (!(std::abs(k) < 1)) continue;
      const double gamma = std::acos(k);
      add(s.psi - gamma), add(s.psi + gamma);
    }
  }
  std::sort(out, out + n);
  return n;
}

}  // namespace

double disk_annulus_sector_area(double x, double y, double r, const AnnulusSector& sec) {
  const double theta0 = std::max(sec.theta0, 0.0), theta1 = std::min(sec.theta1, pi);  // upper half plane
  if (!(r > 0) || !(sec.r_out > sec.r_in) || !(theta1 > theta0)) return 0.0;
  const double a = x - sec.cx, b = y - sec.cy;
  if (far_from_annulus(a, b, r, sec.r_in, sec.r_out)) return 0.0;
  const double mid = 0.5 * (theta0 + theta1);
  const Setup s = make_setup(a, b, r, sec.r_in, sec.r_out, mid);
  double lo, hi;
  bool unclipped;
  if (!angular_range(s, theta0, theta1, lo, hi, unclipped)) return 0.0;
  if (unclipped && s.d - r >= sec.r_in && s.d + r <= sec.r_out) return pi * r * r;  // fully inside
  double cross[6];
  const int n = breakpoints(s, lo, hi, mid, cross);
  Sweep sweep(s.g, lo);
  double area = 0.0;
  for (int i = 0; i < n; ++i) area += sweep.advance(cross[i]);
  area += sweep.advance(hi);
  return std::max(area, 0.0);
}

double disk_annulus_sector_areas(double x, double y, double r, double cx, double cy, double r_in,
                                 double r_out, int n_sectors, double* out) {
  if (n_sectors <= 0) return 0.0;
  std::fill(out, out + n_sectors, 0.0);
  if (!(r > 0) || !(r_out > r_in)) return 0.0;
  const double a = x - cx, b = y - cy;
  if (far_from_annulus(a, b, r, r_in, r_out)) return 0.0;
  const Setup s = make_setup(a, b, r, r_in, r_out, 0.5 * pi);
  double lo, hi;
  bool unclipped;
  if (!angular_range(s, 0.0, pi, lo, hi, unclipped)) return 0.0;
  const double width = pi / n_sectors;
  double cross[6];
  const int n = breakpoints(s, lo, hi, 0.5 * pi, cross);
  Sweep sweep(s.g, lo);
  double total = 0.0;
  int j = 0;
  // From the sector holding lo until hi is reached (the last sector takes what rounding leaves).
  for (int k = std::clamp(static_cast<int>(lo / width), 0, n_sectors - 1); k < n_sectors; ++k) {
    const double edge = k + 1 == n_sectors ? hi : std::min(hi, (k + 1) * width);
    double area = 0.0;
    for (; j < n && cross[j] < edge; ++j) area += sweep.advance(cross[j]);
    area += sweep.advance(edge);
    out[k] = std::max(area, 0.0);
    total += out[k];
    if (edge >= hi) break;
  }
  return total;
}

}  // namespace hopper

// Exact disk areas in the key area's sectors (measure/annulus_area) and in grid cells
// (measure/disk_area), checked against an independent quadrature oracle and closed forms.
//
// The oracle integrates, over x, the exact length of the vertical line's intersection with
// (disk ∩ region) (an interval computation). It splits [x - r, x + r] at every x where that
// length has a kink (circle extremes, every pairwise intersection of the circles and lines
// bounding the shapes) and maps each piece by x = a + (b - a)(1 - cos t)/2, which turns the
// square-root ends of circular chords into analytic functions of t; Gauss-Legendre in t then
// converges to rounding (checked below by comparing two orders).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "measure/annulus_area.hpp"
#include "measure/disk_area.hpp"

namespace hopper {
namespace {

constexpr double pi = std::numbers::pi;

struct Disk {
  double x, y, r;
};

// ---- oracle -----------------------------------------------------------------------------

struct GaussLegendre {
  std::vector<double> node, weight;  // on [-1, 1]
  explicit GaussLegendre(int n) : node(n), weight(n) {
    for (int i = 0; i < n; ++i) {
      long double x = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 0;
      for (int it = 0; it < 100; ++it) {
        long double p0 = 1, p1 = x;
        for (int k = 2; k <= n; ++k) {
          const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
          p0 = p1, p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1);
        const long double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-19L) break;
      }
      node[i] = static_cast<double>(x);
      weight[i] = static_cast<double>(2 / ((1 - x * x) * dp * dp));
    }
  }
};

double integrate(const std::function<double(double)>& f, std::vector<double> breaks, int order) {
  static thread_local std::vector<GaussLegendre> rules;
  auto it = std::find_if(rules.begin(), rules.end(), [&](const auto& g) { return int(g.node.size()) == order; });
  const GaussLegendre& gl = it != rules.end() ? *it : rules.emplace_back(order);
  std::sort(breaks.begin(), breaks.end());
  double total = 0;
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i], b = breaks[i + 1];
    if (!(b > a)) continue;
    double s = 0;
    for (int k = 0; k < order; ++k) {
      const double t = 0.5 * pi * (1 + gl.node[k]);
      s += gl.weight[k] * f(a + 0.5 * (b - a) * (1 - std::cos(t))) * std::sin(t);
    }
    total += s * 0.5 * (b - a) * 0.5 * pi;
  }
  return total;
}

double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

// x-coordinates of the intersections of two circles (and the foot between them: harmless).
void circle_circle_x(double x1, double y1, double r1, double x2, double y2, double r2, std::vector<double>& out) {
  const double dx = x2 - x1, dy = y2 - y1, d = std::hypot(dx, dy);
  if (d == 0) return;
  const double a = (d * d + r1 * r1 - r2 * r2) / (2 * d), h = std::sqrt(std::max(0.0, r1 * r1 - a * a));
  const double fx = x1 + a * dx / d;
  out.insert(out.end(), {fx, fx - h * dy / d, fx + h * dy / d});
}

// x-coordinates where the line through (px, py) with direction angle th meets a circle.
void line_circle_x(double px, double py, double th, double x, double y, double r, std::vector<double>& out) {
  const double ux = std::cos(th), uy = std::sin(th), m = ux * (x - px) + uy * (y - py);
  const double q = std::sqrt(std::max(0.0, m * m - ((x - px) * (x - px) + (y - py) * (y - py) - r * r)));
  out.insert(out.end(), {px + m * ux, px + (m - q) * ux, px + (m + q) * ux});
}

std::vector<double> clip_breaks(std::vector<double> b, const Disk& k) {
  std::vector<double> out{k.x - k.r, k.x + k.r};
  for (double x : b)
    if (x > k.x - k.r && x < k.x + k.r) out.push_back(x);
  return out;
}

double oracle_sector_area(const Disk& k, const AnnulusSector& s, int order = 128) {
  const double c0 = std::cos(s.theta0), s0 = std::sin(s.theta0), c1 = std::cos(s.theta1), s1 = std::sin(s.theta1);
  auto length = [&](double x) {
    const double dx = x - k.x, X = x - s.cx;
    const double half = std::sqrt(std::max(0.0, k.r * k.r - dx * dx));
    double lo = k.y - s.cy - half, hi = k.y - s.cy + half;  // the disk's chord, relative to cy
    lo = std::max(lo, 0.0);
    // cross(u0, p) >= 0: c0 Y >= s0 X;  cross(p, u1) >= 0: -c1 Y >= -s1 X.
    for (auto [alpha, beta] : {std::pair{c0, s0 * X}, std::pair{-c1, -s1 * X}}) {
      if (alpha > 0) lo = std::max(lo, beta / alpha);
      else if (alpha < 0) hi = std::min(hi, beta / alpha);
      else if (beta > 0) return 0.0;
    }
    if (!(hi > lo)) return 0.0;
    const double so = std::sqrt(std::max(0.0, s.r_out * s.r_out - X * X));
    const double si = std::sqrt(std::max(0.0, s.r_in * s.r_in - X * X));
    return overlap(lo, hi, -so, so) - overlap(lo, hi, -si, si);
  };
  std::vector<double> b{s.cx, s.cx - s.r_in, s.cx + s.r_in, s.cx - s.r_out, s.cx + s.r_out};
  circle_circle_x(k.x, k.y, k.r, s.cx, s.cy, s.r_in, b);
  circle_circle_x(k.x, k.y, k.r, s.cx, s.cy, s.r_out, b);
  for (double th : {0.0, s.theta0, s.theta1}) {
    for (double rho : {s.r_in, s.r_out}) b.insert(b.end(), {s.cx + rho * std::cos(th), s.cx - rho * std::cos(th)});
    line_circle_x(s.cx, s.cy, th, k.x, k.y, k.r, b);
  }
  return integrate(length, clip_breaks(b, k), order);
}

double oracle_rect_area(const Disk& k, double x0, double y0, double x1, double y1, int order = 128) {
  auto length = [&](double x) {
    if (x < x0 || x > x1) return 0.0;
    const double half = std::sqrt(std::max(0.0, k.r * k.r - (x - k.x) * (x - k.x)));
    return overlap(k.y - half, k.y + half, y0, y1);
  };
  std::vector<double> b{x0, x1};
  for (double y : {y0, y1}) line_circle_x(k.x, y, 0.0, k.x, k.y, k.r, b);
  return integrate(length, clip_breaks(b, k), order);
}

AnnulusSector half_annulus(double cx, double cy, double r_in, double r_out) { return {cx, cy, r_in, r_out, 0.0, pi}; }

// The agreement asked of an exact area: 1e-9 relative, or 1e-12 r^2 when the area is tiny.
double tolerance(double area, double r) { return std::max(1e-9 * std::abs(area), 1e-12 * r * r); }

double sector_area(const Disk& k, const AnnulusSector& s) { return disk_annulus_sector_area(k.x, k.y, k.r, s); }

std::vector<double> sector_areas(const Disk& k, const AnnulusSector& s, int n, double* total = nullptr) {
  std::vector<double> out(n, -1.0);
  const double sum = disk_annulus_sector_areas(k.x, k.y, k.r, s.cx, s.cy, s.r_in, s.r_out, n, out.data());
  if (total) *total = sum;
  return out;
}

// ---- the oracle itself --------------------------------------------------------------------

TEST(AnnulusAreaOracle, ReproducesClosedFormsAndConverges) {
  const AnnulusSector s = half_annulus(0.3, -0.2, 1.0, 1.7);
  EXPECT_NEAR(oracle_sector_area({0.3 + 1.35, 0.1, 0.3}, s), pi * 0.09, 1e-14);            // disk inside
  EXPECT_NEAR(oracle_sector_area({0.3, -0.2, 5.0}, s), 0.5 * pi * (1.7 * 1.7 - 1.0), 1e-13);  // covers it
  const AnnulusSector w{0.3, -0.2, 0.4, 1.7, 0.3, 1.9};
  EXPECT_NEAR(oracle_sector_area({0.5, 0.0, 4.0}, w), 0.5 * 1.6 * (1.7 * 1.7 - 0.16), 1e-13);
  EXPECT_NEAR(oracle_rect_area({0.1, 0.2, 0.7}, -0.1, -5, 5, 5), 0.5 * pi * 0.49 + 0.49 * (std::asin(2.0 / 7) + (2.0 / 7) * std::sqrt(1 - 4.0 / 49)), 1e-14);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const Disk k{0.3 + 1.5 * u(rng), -0.2 + 1.5 * u(rng), 0.2 + 0.6 * (u(rng) + 1)};
    EXPECT_NEAR(oracle_sector_area(k, s, 128), oracle_sector_area(k, s, 256), 1e-14) << i;
    EXPECT_NEAR(oracle_sector_area(k, w, 128), oracle_sector_area(k, w, 256), 1e-14) << i;
  }
}

// ---- random placements ----------------------------------------------------------------------

struct RandomCase {
  Disk disk;
  AnnulusSector sector;
};

// Disks placed around the annulus (most overlap it, some do not), radii from a tenth of the
// annulus width to several times it, sectors of every width; a tenth with r_in = 0.
RandomCase random_case(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  AnnulusSector s{};
  s.cx = 2 * u(rng) - 1, s.cy = 2 * u(rng) - 1;
  s.r_in = u(rng) < 0.1 ? 0.0 : 0.2 + 2 * u(rng);
  s.r_out = s.r_in + 0.1 + 1.5 * u(rng);
  const double r = (s.r_out - s.r_in) * std::exp(std::log(0.1) + std::log(40.0) * u(rng));
  const double rho = std::max(0.0, s.r_in - r - 0.1) + (s.r_out - std::max(0.0, s.r_in - r - 0.1) + r + 0.1) * u(rng);
  const double phi = -0.4 + (pi + 0.8) * u(rng);
  const double t0 = pi * u(rng), t1 = pi * u(rng);
  s.theta0 = std::min(t0, t1), s.theta1 = std::max(t0, t1);
  if (u(rng) < 0.25) s.theta0 = 0, s.theta1 = pi;
  return {{s.cx + rho * std::cos(phi), s.cy + rho * std::sin(phi), r}, s};
}

TEST(AnnulusArea, MatchesOracleOnRandomPlacements) {
  std::mt19937_64 rng(20240611);
  int overlapping = 0;
  for (int i = 0; i < 4000; ++i) {
    const auto [k, s] = random_case(rng);
    const double want = oracle_sector_area(k, s);
    overlapping += want > 0;
    EXPECT_NEAR(sector_area(k, s), want, tolerance(want, k.r)) << "case " << i;
  }
  EXPECT_GT(overlapping, 2000);
}

TEST(AnnulusArea, SectorsMatchOracleAndSumToTheWhole) {
  std::mt19937_64 rng(99);
  for (int i = 0; i < 600; ++i) {
    auto [k, s] = random_case(rng);
    const int n = 1 + int(rng() % 24);
    double total = 0;
    const std::vector<double> parts = sector_areas(k, s, n, &total);
    const double whole = sector_area(k, half_annulus(s.cx, s.cy, s.r_in, s.r_out));
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      sum += parts[j];
      const AnnulusSector sj{s.cx, s.cy, s.r_in, s.r_out, j * pi / n, (j + 1) * pi / n};
      const double want = oracle_sector_area(k, sj);
      EXPECT_NEAR(parts[j], want, tolerance(want, k.r)) << "case " << i << " sector " << j << "/" << n;
    }
    EXPECT_EQ(total, sum);
    EXPECT_NEAR(sum, whole, 1e-12 * std::max(whole, k.r * k.r)) << "case " << i;
  }
}

// ---- named edge cases ------------------------------------------------------------------------

const AnnulusSector key{0.4, 0.25, 1.0, 1.5, 0.0, pi};  // r_in = D/2, r_out = D/2 + sigma

TEST(AnnulusArea, DiskFarInsideIsItsWholeArea) {
  EXPECT_DOUBLE_EQ(sector_area({0.4 + 1.25 * std::cos(1.0), 0.25 + 1.25 * std::sin(1.0), 0.2}, key), pi * 0.04);
  // ... also through the general sweep: a sector wider than the disk's angular range.
  const AnnulusSector wedge{0.4, 0.25, 1.0, 1.5, 0.5, 1.5};
  const Disk k{0.4 + 1.25 * std::cos(1.0), 0.25 + 1.25 * std::sin(1.0), 0.2};
  double total = 0;
  sector_areas(k, key, 1, &total);
  EXPECT_NEAR(total, pi * 0.04, 1e-15);
  EXPECT_NEAR(sector_area(k, wedge), pi * 0.04, 1e-15);
}

TEST(AnnulusArea, FarDisksAreZero) {
  EXPECT_EQ(sector_area({0.4, 0.25 - 0.3, 0.3}, key), 0.0);        // touches the baseline from below
  EXPECT_NEAR(sector_area({0.4, 0.25 + 1.8, 0.3}, key), 0.0, 1e-15);  // touches the outer circle from outside
  EXPECT_NEAR(sector_area({0.4, 0.25 + 0.6, 0.4}, key), 0.0, 1e-15);  // touches the inner circle from the hole
  EXPECT_EQ(sector_area({5.0, 5.0, 0.3}, key), 0.0);
  std::vector<double> parts = sector_areas({5.0, 5.0, 0.3}, key, 6);
  for (double p : parts) EXPECT_EQ(p, 0.0);
}

TEST(AnnulusArea, TangentToEachCircle) {
  const double r = 0.2;
  // Centred on the baseline: exactly half the disk is in the key area.
  EXPECT_NEAR(sector_area({0.4 + 1.5 - r, 0.25, r}, key), 0.5 * pi * r * r, 1e-15);  // inside the outer circle
  EXPECT_NEAR(sector_area({0.4 - 1.0 - r, 0.25, r}, key), 0.5 * pi * r * r, 1e-15);  // outside the inner circle
  // Tangent from inside the outer circle while crossing the inner one, and vice versa.
  for (const Disk k : {Disk{0.4 + (1.5 - 0.35) * std::cos(1.1), 0.25 + (1.5 - 0.35) * std::sin(1.1), 0.35},
                       Disk{0.4 + (1.0 + 0.35) * std::cos(2.1), 0.25 + (1.0 + 0.35) * std::sin(2.1), 0.35},
                       Disk{0.4 + (1.5 - 0.7) * std::cos(0.3), 0.25 + (1.5 - 0.7) * std::sin(0.3), 0.7}}) {
    const double want = oracle_sector_area(k, key);
    EXPECT_GT(want, 0.0);
    EXPECT_NEAR(sector_area(k, key), want, tolerance(want, k.r));
    // Nudged by 1e-9 r either way, the area moves by about that much, not more.
    for (const double nudge : {-1e-9, 1e-9}) {
      const Disk moved{k.x, k.y, k.r * (1 + nudge)};
      EXPECT_NEAR(sector_area(moved, key), sector_area(k, key), 1e-8 * k.r * k.r);
      EXPECT_NEAR(sector_area(moved, key), oracle_sector_area(moved, key), tolerance(want, k.r));
    }
  }
  // Tangent from inside the hole and from outside the outer circle: no overlap.
  EXPECT_NEAR(sector_area({0.4 + 0.65 * std::cos(0.7), 0.25 + 0.65 * std::sin(0.7), 0.35}, key), 0.0, 1e-15);
  EXPECT_NEAR(sector_area({0.4 + 1.85 * std::cos(2.7), 0.25 + 1.85 * std::sin(2.7), 0.35}, key), 0.0, 1e-15);
}

TEST(AnnulusArea, TangentToTheBaseline) {
  const double r = 0.2;
  EXPECT_NEAR(sector_area({0.4 + 1.25, 0.25 + r, r}, key), pi * r * r, 1e-14);  // from above
  EXPECT_EQ(sector_area({0.4 - 1.25, 0.25 - r, r}, key), 0.0);                  // from below
  const Disk k{0.4 + 1.35, 0.25 + 0.3, 0.3};  // tangent to the baseline and the outer circle crossing
  EXPECT_NEAR(sector_area(k, key), oracle_sector_area(k, key), tolerance(oracle_sector_area(k, key), 0.3));
}

TEST(AnnulusArea, CentredOnTheAnnulusCentre) {
  auto ring = [](double r_lo, double r_hi, double dtheta) { return 0.5 * dtheta * (r_hi * r_hi - r_lo * r_lo); };
  EXPECT_EQ(sector_area({0.4, 0.25, 0.7}, key), 0.0);
  EXPECT_NEAR(sector_area({0.4, 0.25, 1.0}, key), 0.0, 1e-15);
  EXPECT_NEAR(sector_area({0.4, 0.25, 1.2}, key), ring(1.0, 1.2, pi), 1e-14);
  EXPECT_NEAR(sector_area({0.4, 0.25, 1.5}, key), ring(1.0, 1.5, pi), 1e-14);
  EXPECT_NEAR(sector_area({0.4, 0.25, 3.0}, key), ring(1.0, 1.5, pi), 1e-14);
  EXPECT_NEAR(sector_area({0.4, 0.25, 1.2}, {0.4, 0.25, 0.0, 1.5, 0.3, 1.1}), ring(0.0, 1.2, 0.8), 1e-14);
  const std::vector<double> parts = sector_areas({0.4, 0.25, 1.2}, key, 7);
  for (double p : parts) EXPECT_NEAR(p, ring(1.0, 1.2, pi / 7), 1e-14);
  // Barely off centre with the rim on a circle: the crossings are ill-conditioned, the area is not.
  for (double eps : {1e-15, 1e-12, 1e-9}) {
    for (double r : {1.0, 1.5}) {
      const Disk k{0.4 + eps, 0.25 + 0.5 * eps, r};
      EXPECT_NEAR(sector_area(k, key), ring(1.0, r, pi), 4 * eps * r + 1e-14) << eps << " " << r;
      EXPECT_NEAR(sector_area(k, key), oracle_sector_area(k, key), 1e-12) << eps << " " << r;
    }
  }
}

TEST(AnnulusArea, StraddlesInnerOuterAndBaselineAtOnce) {
  for (const Disk k : {Disk{0.4 + 1.25, 0.25 + 0.05, 0.4}, Disk{0.4 - 1.2, 0.25 - 0.1, 0.45}, Disk{0.4 + 1.3, 0.25, 0.31}}) {
    const double want = oracle_sector_area(k, key);
    EXPECT_NEAR(sector_area(k, key), want, tolerance(want, k.r));
    double total = 0;
    const std::vector<double> parts = sector_areas(k, key, 12, &total);
    EXPECT_NEAR(total, want, tolerance(want, k.r));
    for (int j = 0; j < 12; ++j) {
      const double w = oracle_sector_area(k, {key.cx, key.cy, key.r_in, key.r_out, j * pi / 12, (j + 1) * pi / 12});
      EXPECT_NEAR(parts[j], w, tolerance(w, k.r)) << j;
    }
  }
}

TEST(AnnulusArea, DiskBiggerThanTheAnnulus) {
  const double whole = 0.5 * pi * (1.5 * 1.5 - 1.0);
  EXPECT_NEAR(sector_area({0.4 + 0.3, 0.25 - 0.2, 2.0}, key), whole, 1e-14);  // covers it all
  const std::vector<double> parts = sector_areas({0.4 + 0.3, 0.25 - 0.2, 2.0}, key, 9);
  for (double p : parts) EXPECT_NEAR(p, whole / 9, 1e-14);
  for (const Disk k : {Disk{0.4 + 1.3, 0.25 + 0.2, 0.9}, Disk{0.4, 0.25 + 1.2, 0.8}, Disk{0.4 - 0.5, 0.25 + 0.5, 1.1}}) {
    const double want = oracle_sector_area(k, key);
    EXPECT_NEAR(sector_area(k, key), want, tolerance(want, k.r));
  }
}

TEST(AnnulusArea, DiskOnASectorBoundaryRaySplitsInHalves) {
  const int n = 8;
  const double th = 3 * pi / n, r = 0.1;
  const Disk k{key.cx + 1.25 * std::cos(th), key.cy + 1.25 * std::sin(th), r};
  const std::vector<double> parts = sector_areas(k, key, n);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(parts[j], (j == 2 || j == 3) ? 0.5 * pi * r * r : 0.0, 1e-15) << j;
  EXPECT_NEAR(sector_area(k, {key.cx, key.cy, key.r_in, key.r_out, th, pi}), 0.5 * pi * r * r, 1e-15);
  // On the ray and crossing both circles: still mirror-symmetric about the ray.
  const Disk big{key.cx + 1.25 * std::cos(th), key.cy + 1.25 * std::sin(th), 0.3};
  const AnnulusSector left{key.cx, key.cy, key.r_in, key.r_out, th, th + 0.5};
  const AnnulusSector right{key.cx, key.cy, key.r_in, key.r_out, th - 0.5, th};
  EXPECT_NEAR(sector_area(big, left), sector_area(big, right), 1e-14);
  EXPECT_NEAR(sector_area(big, left), oracle_sector_area(big, left), tolerance(sector_area(big, left), 0.3));
}

TEST(AnnulusArea, DegenerateRegionsAndRimThroughTheCentre) {
  EXPECT_EQ(sector_area({1.6, 0.5, 0.3}, {0.4, 0.25, 1.0, 1.5, 0.7, 0.7}), 0.0);  // zero-width sector
  EXPECT_EQ(sector_area({1.6, 0.5, 0.3}, {0.4, 0.25, 1.5, 1.5, 0.0, pi}), 0.0);   // zero-width annulus
  EXPECT_EQ(sector_area({1.6, 0.5, 0.0}, key), 0.0);
  // r_in = 0: the disk's part in the upper half of a disk; the rim through the centre.
  const AnnulusSector half_disk{0.4, 0.25, 0.0, 1.5, 0.0, pi};
  EXPECT_NEAR(sector_area({0.4, 0.25, 0.5}, half_disk), 0.5 * pi * 0.25, 1e-15);
  for (const Disk k : {Disk{0.4 + 0.3, 0.25 + 0.4, 0.5}, Disk{0.4 + 0.5, 0.25, 0.5}, Disk{0.4 + 0.2, 0.25 - 0.1, 0.9}}) {
    for (const AnnulusSector& s : {half_disk, key, AnnulusSector{0.4, 0.25, 0.0, 1.5, 0.4, 2.2}}) {
      const double want = oracle_sector_area(k, s);
      EXPECT_NEAR(sector_area(k, s), want, tolerance(want, k.r));
    }
  }
  // Rim orthogonal to the outer circle: the crossing lies on a tangent ray from the centre.
  const double r = 0.5, d = std::hypot(r, 1.5);
  for (double phi : {0.6, 1.4, 2.5}) {
    const Disk k{0.4 + d * std::cos(phi), 0.25 + d * std::sin(phi), r};
    const double want = oracle_sector_area(k, key);
    EXPECT_NEAR(sector_area(k, key), want, tolerance(want, r)) << phi;
  }
}

// Found by a 100k-case stress run of degenerate placements (each once gave a wrong area).
TEST(AnnulusArea, CoincidentBreakpointsUnderRounding) {
  // c on the rim (2e-16 r inside it) with r_in = 0: rays whose far end is c itself (rho_+ = 0,
  // a tie with r_in at rounding level) must not decide the far end on the other rays.
  const Disk on_rim{-1.1427658001071206, -0.34726214758353435, 1.4753210081400476};
  const AnnulusSector half_disk{0.26917774577198439, 0.080508235109921777, 0.0, 1.4151159430616436, 0.0, pi};
  EXPECT_NEAR(sector_area(on_rim, half_disk), oracle_sector_area(on_rim, half_disk), 1e-12);
  double total = 0;
  sector_areas(on_rim, half_disk, 5, &total);
  EXPECT_NEAR(total, oracle_sector_area(on_rim, half_disk), 1e-12);
  // The rim orthogonal to the inner circle, the crossing on the tangent ray that lies on the
  // baseline: a sliver of 6.3e-14 (8e-11 r^2), once off by 1.1e-12 r^2 because the rounded
  // range end sat 6e-16 rad outside the tangent ray.
  const Disk sliver{-2.0670671953008899, 0.7271405029415865, 0.028006938449759509};
  const AnnulusSector s{-0.34521182794969796, 0.7551474359539736, 1.7218553672627515, 1.878712776527057, 0, pi};
  const double want = 6.3262075917437317e-14;  // mpmath, 40 digits
  EXPECT_NEAR(oracle_sector_area(sliver, s), want, 1e-20);
  EXPECT_NEAR(sector_area(sliver, s), want, 1e-13 * sliver.r * sliver.r);
}

// ---- grid cells (measure/disk_area) ---------------------------------------------------------

TEST(DiskRectArea, MatchesOracle) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i) {
    const Disk k{u(rng) - 0.5, u(rng) - 0.5, 0.05 + u(rng)};
    double x0 = k.x + 2.4 * k.r * (u(rng) - 0.5) - 0.3 * k.r, y0 = k.y + 2.4 * k.r * (u(rng) - 0.5) - 0.3 * k.r;
    double x1 = x0 + 2.5 * k.r * u(rng), y1 = y0 + 2.5 * k.r * u(rng);
    if (i % 10 == 1) x0 = k.x;             // an edge through the centre
    if (i % 10 == 2) y1 = k.y + k.r;       // tangent to the top
    if (i % 10 == 3) x1 = k.x - k.r;       // tangent from outside
    if (i % 10 == 4) x0 = k.x, y0 = k.y;   // a corner on the centre
    if (i % 10 == 5) x0 = k.x - k.r * std::sqrt(0.5), y0 = k.y - k.r * std::sqrt(0.5);  // a corner on the rim
    const double want = oracle_rect_area(k, x0, y0, x1, y1);
    EXPECT_NEAR(disk_rect_area(k.x, k.y, k.r, x0, y0, x1, y1), want, tolerance(want, k.r)) << "case " << i;
  }
}

// A cell edge just inside a grain's leftmost/rightmost/lowest/highest point: the area is a
// thin circular segment, known in closed form from the exact gap g = r - (edge distance).
// (asin(x / r) in the primitive once made this 8e-10 r^2 wrong for g = 1e-15 r.)
TEST(DiskRectArea, EdgeJustInsideAnExtremeIsExact) {
  for (const double r : {1.0, 0.7, 0.3, 1.3e-3}) {
    for (const double f : {1e-15, 1e-12, 1e-10, 1e-7, 1e-4, 0.3}) {
      const double cx = 0.37, cy = -0.21, edge = r * (1 - f), g = r - edge;
      const double want = 2 * r * r * std::asin(std::sqrt(g / (2 * r))) - (r - g) * std::sqrt(g * (2 * r - g));
      const double big = 10 * r;
      for (const double got : {disk_rect_area(cx, cy, r, cx + edge, cy - big, cx + big, cy + big),
                               disk_rect_area(cx, cy, r, cx - big, cy - big, cx - edge, cy + big),
                               disk_rect_area(cx, cy, r, cx - big, cy + edge, cx + big, cy + big),
                               disk_rect_area(cx, cy, r, cx - big, cy - big, cx + big, cy - edge)})
        EXPECT_NEAR(got, want, tolerance(want, r)) << "r " << r << " gap/r " << f;
    }
  }
}

TEST(DiskRectArea, GridOfCellsSumsToTheDiskArea) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 300; ++i) {
    const Disk k{4 * u(rng) - 2, 4 * u(rng) - 2, 0.05 + u(rng)};
    const double cell = k.r * std::exp(std::log(0.05) + std::log(60.0) * u(rng));  // 0.05 r .. 3 r
    const double ox = -2 - cell * u(rng), oy = -2 - cell * u(rng);
    const int i0 = int(std::floor((k.x - k.r - ox) / cell)), i1 = int(std::floor((k.x + k.r - ox) / cell));
    const int j0 = int(std::floor((k.y - k.r - oy) / cell)), j1 = int(std::floor((k.y + k.r - oy) / cell));
    double total = 0;
    for (int a = i0; a <= i1; ++a)
      for (int b = j0; b <= j1; ++b)
        total += disk_rect_area(k.x, k.y, k.r, ox + a * cell, oy + b * cell, ox + (a + 1) * cell, oy + (b + 1) * cell);
    EXPECT_NEAR(total, pi * k.r * k.r, 1e-12 * pi * k.r * k.r) << "case " << i << " cell/r " << cell / k.r;
  }
}

}  // namespace
}  // namespace hopper

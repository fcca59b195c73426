#include "disk_area.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hopper {
namespace {

// Area of the disk at the origin inside the quadrant {x <= X, y <= Y}: the integral over
// x of the chord height below Y, using the primitive of sqrt(r^2 - x^2).
double quadrant_area(double X, double Y, double r) {
  if (X <= -r || Y <= -r) return 0.0;
  X = std::min(X, r);
  const double r2 = r * r;
  // The half chord from (r - x)(r + x), and the angle as atan2 of it: asin(x / r) would turn
  // the rounding of x / r near |x| = r into an error of order r^2 sqrt(eps) (a cell edge just
  // inside a grain's extreme gave 8e-10 r^2).
  auto half_chord = [&](double x) { return std::sqrt(std::max((r - x) * (r + x), 0.0)); };
  auto P = [&](double x) {  // integral_0^x sqrt(r^2 - t^2) dt
    x = std::clamp(x, -r, r);
    const double s = half_chord(x);
    return 0.5 * (x * s + r2 * std::atan2(x, s));
  };
  auto chord = [&](double a, double b) { return b > a ? 2.0 * (P(b) - P(a)) : 0.0; };  // full height 2s
  if (Y >= r) return chord(-r, X);
  const double xs = half_chord(Y);  // where the line y = Y meets the circle
  // On |x| < xs the height is Y + s(x); outside it is 2 s(x) if Y > 0, else 0.
  auto lower = [&](double a, double b) {  // integral of (Y + s) over [a, b] within [-xs, xs]
    a = std::max(a, -xs), b = std::min(b, xs);
    return b > a ? Y * (b - a) + (P(b) - P(a)) : 0.0;
  };
  double area = lower(-xs, X);
  if (Y > 0) area += chord(-r, std::min(X, -xs)) + chord(xs, X);
  return area;
}

}  // namespace

double disk_rect_area(double cx, double cy, double r, double x0, double y0, double x1, double y1) {
  if (x1 <= x0 || y1 <= y0) return 0.0;
  x0 -= cx, x1 -= cx, y0 -= cy, y1 -= cy;
  if (x1 <= -r || x0 >= r || y1 <= -r || y0 >= r) return 0.0;
  if (x0 <= -r && x1 >= r && y0 <= -r && y1 >= r) return std::numbers::pi * r * r;
  const double a = quadrant_area(x1, y1, r) - quadrant_area(x0, y1, r) - quadrant_area(x1, y0, r) +
                   quadrant_area(x0, y0, r);
  return std::max(a, 0.0);
}

}  // namespace hopper

// Exact area of a disk inside the key area (physics.md §6.2, paper Eq. 5 and Fig. 1b-c) and inside
// its angular sectors (paper Fig. 7): the half annulus centred on the outlet centre, inner
// radius D/2, outer radius D/2 + sigma, upper half plane only. Analytic, not sampled.
//
// Method (docs/physics.md, "Exact areas"): polar integration about the annulus centre c.
// The ray from c at angle theta meets the disk in [rho_-, rho_+]; the area is the integral
// over theta of (clamp(rho_+)^2 - clamp(rho_-)^2) / 2, clamp to [r_in, r_out]. Between
// breakpoints (sector edges, tangent rays, disk-circle intersections) each clamped term is
// either a constant radius or follows the disk's rim, whose integral is the closed-form
// Green's term 1/2 int (x dy - y dx) of a circular arc. The integrand is continuous in theta,
// so a breakpoint that rounding moves (near tangency) costs only a rounding-sized area.
#pragma once

namespace hopper {

// Region: points p with r_in <= |p - c| <= r_out and angle(p - c) in [theta0, theta1],
// 0 <= theta0 <= theta1 <= pi (angles from the +x axis about c, so only the upper half plane
// y >= cy). theta0 = 0, theta1 = pi is the whole half annulus. Lengths in any one unit,
// angles in radians; r_in = 0 is allowed (a half disk or a circular sector).
struct AnnulusSector {
  double cx, cy, r_in, r_out, theta0, theta1;
};

// Area of the disk (x, y, r) inside the annulus sector s (0 when r <= 0, r_out <= r_in
// or theta1 <= theta0; angles outside [0, pi] are clipped to it).
double disk_annulus_sector_area(double x, double y, double r, const AnnulusSector& s);

// Area of the disk (x, y, r) inside each of the n_sectors equal sectors of the half annulus
// (c, r_in, r_out): sector k spans theta in [k pi / n, (k + 1) pi / n]. Fills out[0..n-1]
// (one sweep over the sectors the disk reaches: cheaper than n calls) and returns their sum,
// the disk's area in the whole half annulus (A_i of physics.md §6.2).
double disk_annulus_sector_areas(double x, double y, double r, double cx, double cy, double r_in,
                                 double r_out, int n_sectors, double* out);

}  // namespace hopper

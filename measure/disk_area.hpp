// Exact areas of a disk inside axis-aligned regions (not sampled): the packing
// fractions of physics.md §6 (bulk pile, grid cells, the key area's sectors) are built on these.
#pragma once

namespace hopper {

// Area of the disk (cx, cy, r) inside the rectangle [x0, x1] x [y0, y1].
double disk_rect_area(double cx, double cy, double r, double x0, double y0, double x1, double y1);

}  // namespace hopper

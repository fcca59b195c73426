// Packing fraction of a rectangle: the exact area of every grain inside it over its area.
#pragma once
#include "core/snapshot.hpp"

namespace hopper {

struct Rect {
  double x0, y0, x1, y1;
};

double packing_fraction(const Snapshot& s, const Rect& r);

// The settled pile's bulk region: `margin` from the side walls, the floor at `floor_y`
// and the free surface (the highest grain top).
Rect bulk_region(const Snapshot& s, double width, double floor_y, double margin);

// Height of a pile's free surface: the mean over columns of width `bin` across [0, width]
// of the highest grain top in each column (the single highest grain overstates it).
double surface_height(const Snapshot& s, double width, double bin);

}  // namespace hopper

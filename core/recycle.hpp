// Where a grain that left through the bottom re-enters (physics.md §1, "recycling"): at
// y + H with x and velocity kept; if that spot overlaps a grain it is moved sideways
// in steps of a quarter radius, nearest first; if no spot on that line is free it
// waits in the queue (the caller retries later). Shared by both engines.
// Order: the queue first (FIFO), then the grains that left since the last check, in id
// order; the grains of one removal edit join the queue in id order.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace hopper {

struct Disk {
  double x, y, r;
};

// Returns the x nearest to `x` in [xmin + r, xmax - r] at height y where a disk of
// radius r overlaps none of `others` (gap >= `gap`), or nothing.
std::optional<double> free_spot_x(double x, double y, double r, std::span<const Disk> others, double xmin,
                                  double xmax, double gap = 0.0);

// The disks a grain re-entering at a height in [y_lo, y_hi] could overlap, gathered the
// same way by both engines: every active grain whose centre lies within one largest
// diameter of that band (two radii never exceed it), then each grain placed.
class ReentryNeighbours {
 public:
  void reserve(std::size_t n) { near_.reserve(n); }  // then a check does not allocate
  void begin(double y_lo, double y_hi, double d_max) {
    lo_ = y_lo - d_max, hi_ = y_hi + d_max;
    near_.clear();
  }
  void add_if_near(double x, double y, double r) {  // any active grain
    if (y > lo_ && y < hi_) near_.push_back({x, y, r});
  }
  // free_spot_x among them, in [xmin, xmax]; a grain placed blocks those placed after it.
  std::optional<double> place(double x, double y, double r, double xmin, double xmax) {
    const auto fx = free_spot_x(x, y, r, near_, xmin, xmax);
    if (fx) near_.push_back({*fx, y, r});
    return fx;
  }

 private:
  double lo_ = 0, hi_ = 0;
  std::vector<Disk> near_;
};

// The ids of one removal edit in the order they join the recycling queue: id order.
std::vector<std::uint32_t> reentry_order(std::span<const std::uint32_t> ids);

}  // namespace hopper

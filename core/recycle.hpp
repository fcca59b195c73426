// Where a grain that left through the bottom re-enters (SPEC 1, "recycling"): at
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

// The ids of one removal edit in the order they join the recycling queue: id order.
std::vector<std::uint32_t> reentry_order(std::span<const std::uint32_t> ids);

}  // namespace hopper

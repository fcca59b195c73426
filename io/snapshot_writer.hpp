// Particle snapshots for users: CSV (one row a grain) and VTK PolyData (.vtp, ASCII)
// that ParaView opens directly (points with radius, velocity, species, forces). Atomic.
#pragma once
#include <string>

#include "core/snapshot.hpp"

namespace hopper {

void write_snapshot_csv(const std::string& path, const Snapshot& s);
void write_snapshot_vtp(const std::string& path, const Snapshot& s);

}  // namespace hopper

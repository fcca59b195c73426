// Particle snapshots for users: CSV (one row a grain) and VTK PolyData (.vtp, ASCII)
// that ParaView opens directly (points with radius, velocity, species, forces), and the
// .pvd collection that makes a series of .vtp one time-dependent data set. Atomic.
#pragma once
#include <string>
#include <vector>

#include "core/snapshot.hpp"

namespace hopper {

void write_snapshot_csv(const std::string& path, const Snapshot& s);
void write_snapshot_vtp(const std::string& path, const Snapshot& s);

// One .vtp of a collection: its simulated time and its path relative to the .pvd.
struct PvdEntry {
  double time_s = 0;
  std::string file;
};
// The collection (ParaView's "Collection" file): every entry in the order given.
void write_snapshot_pvd(const std::string& path, const std::vector<PvdEntry>& entries);
// The simulated time a .vtp of write_snapshot_vtp records (its "t_s = " comment); throws
// std::runtime_error naming the file when it has none.
double snapshot_vtp_time(const std::string& path);

}  // namespace hopper

// A run replayed from another code's snapshots: a LAMMPS dump sequence written by the
// deck of `hopper export lammps` becomes one Snapshot per dump and goes through the same
// observers as a run of ours (measure/observers.hpp), phases by dump time: the first dump
// is the opening, then run.transient_s of transient, then run.duration_s measured. So
// the LAMMPS run gets an ordinary results.json (engine "lammps"), measured by our code.
#pragma once
#include <string>

#include "core/scene.hpp"
#include "core/snapshot.hpp"
#include "interop/lammps_dump.hpp"
#include "io/results_record.hpp"

namespace hopper {

// One dump as a Snapshot of scene `s`: grains in id order (LAMMPS ids ranked, so ids
// 1..N become 0..N-1), species from the radius (nearer the big radius: big), mass
// rho pi r^2 T, contact force = LAMMPS's total force minus gravity, f_sum its magnitude
// (a lower bound of the sum of contact-force magnitudes: LAMMPS 2021 has no per-atom
// sum). `prev` (may be null) is the previous dump: a grain whose y jumped up by more
// than H/2 went out through y = 0 and came back at the top (periodic y): generation + 1.
// Throws InputError naming the dump for ids that differ from `prev`'s or a radius that
// is neither of the scene's two.
Snapshot snapshot_from_dump(const Scene& s, const LammpsDumpFrame& f, const Snapshot* prev);

struct ReplayInfo {
  std::string engine = "lammps";
  std::string version;           // of the code that wrote the dumps
  double loop_wall_s = 0;        // its run's wall time (0: unknown)
  std::string pile_from;         // what the run started from, for the results
};

// Reads every dump of `dump_dir` (list_lammps_dumps), checks them (same ids throughout,
// dumps every run.sample_interval_s from the first), and measures them. Throws InputError
// naming the file for bad input. `out_dir` is the observers' (sidecar files such as
// fields.bin; "" writes none).
Results replay_dumps(const Scene& s, const std::string& dump_dir, const ReplayInfo& info,
                     const std::string& out_dir = "");

// The ReplayInfo of a LAMMPS run folder: the version and loop time from log.lammps in
// `dump_dir` or its parent, when there is one.
ReplayInfo lammps_replay_info(const std::string& dump_dir);

}  // namespace hopper

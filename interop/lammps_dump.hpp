// LAMMPS text dumps (`dump custom`), one frame per file, as `hopper export lammps` asks
// for them: ITEM: TIMESTEP, [ITEM: TIME,] ITEM: NUMBER OF ATOMS, ITEM: BOX BOUNDS, ITEM:
// ATOMS with the columns named on its line. Needed: id type x y vx vy radius; read when
// present: omegaz, fx, fy. Every number must be finite. Any problem is an InputError
// naming the file and line (exit 2).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hopper {

struct LammpsDumpFrame {
  std::string file;
  std::int64_t step = 0;
  std::optional<double> time_s;  // ITEM: TIME, when the dump has it
  std::vector<std::int64_t> id;
  std::vector<int> type;
  std::vector<double> x, y, vx, vy, radius;  // SI (units si)
  std::vector<double> omegaz, fx, fy;        // empty when the dump has no such column
  std::size_t size() const { return id.size(); }
};

LammpsDumpFrame read_lammps_dump(const std::string& path);

// The dump files of a folder (every regular file whose name holds a number, e.g.
// dump.12000.txt), ordered by the last number in the name (the step of `dump.*`).
// Throws InputError for a missing or empty folder.
std::vector<std::string> list_lammps_dumps(const std::string& dir);

// From a LAMMPS log: the version ("29 Sep 2021 - Update 2") and the summed "Loop time"
// of its runs; empty / 0 when not found.
struct LammpsLogInfo {
  std::string version;
  double loop_s = 0;
  std::int64_t loop_steps = 0;
};
LammpsLogInfo read_lammps_log(const std::string& path);

}  // namespace hopper

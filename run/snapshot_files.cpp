#include "run/snapshot_files.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "core/binary_io.hpp"
#include "io/snapshot_writer.hpp"

namespace hopper {

void SnapshotFiles::begin_phase(PhaseKind k, const Snapshot& snap) {
  if (k == PhaseKind::open || k == PhaseKind::run) maybe_write(snap);  // the state the flow starts from
}

void SnapshotFiles::maybe_write(const Snapshot& snap) {
  if (open_t_ < 0) open_t_ = snap.time_s;  // the first call: the outlet opening (hopper) or the start (free)
  if (snap.time_s + 1e-12 < next_t_) return;
  next_t_ = open_t_ + s_.output.next_snapshot_s(snap.time_s - open_t_);
  const std::string base = fmt::format("{}/snapshots/snap_{:05d}", dir_, count_++);
  if (s_.output.csv) write_snapshot_csv(base + ".csv", snap), files_.push_back(base + ".csv");
  if (s_.output.vtp) {
    write_snapshot_vtp(base + ".vtp", snap), files_.push_back(base + ".vtp");
    vtp_.push_back({snap.time_s, std::filesystem::path(base).filename().string() + ".vtp"});
    write_snapshot_pvd(dir_ + "/snapshots/snapshots.pvd", vtp_);
  }
}

void SnapshotFiles::save(std::ostream& o) const {
  bin::put(o, next_t_), bin::put(o, count_), bin::put(o, open_t_);
  bin::put(o, std::uint64_t(files_.size()));
  for (const auto& f : files_) bin::put_str(o, f);
  bin::put(o, std::uint64_t(vtp_.size()));
  for (const auto& e : vtp_) bin::put(o, e.time_s), bin::put_str(o, e.file);
}

void SnapshotFiles::load(std::istream& in) {
  bin::get(in, next_t_), bin::get(in, count_), bin::get(in, open_t_);
  std::uint64_t n = 0;
  bin::get(in, n);
  bin::require_records(in, n, 8, "snapshot list");
  files_.resize(n);
  for (auto& f : files_) bin::get_str(in, f);
  vtp_.clear();
  if (in.peek() == std::char_traits<char>::eof()) {  // a checkpoint from before the collection: the times from the files
    for (const auto& f : files_)
      if (f.ends_with(".vtp"))
        vtp_.push_back({snapshot_vtp_time(f), std::filesystem::path(f).filename().string()});
    return;
  }
  bin::get(in, n);
  bin::require_records(in, n, 16, "snapshot collection");
  vtp_.resize(n);
  for (auto& e : vtp_) bin::get(in, e.time_s), bin::get_str(in, e.file);
}

void SnapshotFiles::write(Measurement&) const {}  // the files are listed in Results::snapshots

}  // namespace hopper

// Snapshot files for users (CSV and ParaView .vtp) every output.snapshot_interval_s of
// simulated time from the opening on, denser inside output.dense_snapshot_* (movies): an observer like the measurements, so its place
// in the run (and in a checkpoint) is kept the same way. The .vtp series has its
// collection beside it, snapshots/snapshots.pvd (each .vtp with its simulated time),
// rewritten whole after each .vtp from the list the checkpoint keeps: a resumed run's
// collection lists every snapshot once.
#pragma once
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "io/snapshot_writer.hpp"
#include "measure/observer.hpp"

namespace hopper {

class SnapshotFiles final : public Observer {
 public:
  SnapshotFiles(const Scene& s, std::string out_dir) : s_(s), dir_(std::move(out_dir)) {}
  std::string name() const override { return "snapshot_files"; }
  void begin_phase(PhaseKind k, const Snapshot& snap) override;
  void observe(const Sample& s, Actions&) override { maybe_write(s.snap); }
  void save(std::ostream& out) const override;
  void load(std::istream& in) override;
  void write(Measurement& m) const override;
  const std::vector<std::string>& files() const { return files_; }

 private:
  void maybe_write(const Snapshot& snap);
  const Scene& s_;
  std::string dir_;
  double next_t_ = 0;
  double open_t_ = -1;
  int count_ = 0;
  std::vector<std::string> files_;
  std::vector<PvdEntry> vtp_;  // the collection's entries
};

}  // namespace hopper

// The soft-sphere DEM engine: Hertz-Mindlin contacts with Cundall-Strack history
// (contact_law.hpp), velocity Verlet for translation and rotation, Verlet neighbour
// lists, recycling through the bottom, and blow-up detection (physics.md §3-4).
// Files: dem_engine.cpp (set-up, the integrator and force passes, snapshots),
// dem_recycle.cpp (recycling, grain edits), dem_sanity.cpp (blow-up diagnosis),
// dem_state_io.cpp (the state file), contact_kinematics.hpp (one contact's kinematics).
#pragma once
#include <memory>
#include <vector>

#include "core/blow_up_limits.hpp"
#include "core/contact_law.hpp"
#include "grain_state.hpp"
#include "neighbor_list.hpp"
#include "core/recycle.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"

namespace hopper {

struct DemStats {  // counters for progress lines and benchmarks
  std::uint64_t list_builds = 0, recycled = 0, max_queue = 0;
  std::size_t pairs = 0;
};

class DemEngine final : public Simulator {
 public:
  DemEngine(const Scene& scene, int threads = 1);
  // Below this many grains a scene steps on one thread whatever was asked (dem_engine.cpp).
  static const std::size_t kParallelMinGrains;
  std::string engine_name() const override { return "dem"; }
  void add_grains(std::span<const GrainSpec> grains) override;
  void remove_grains(std::span<const std::uint32_t> ids, RemoveMode mode) override;
  void kick_grains(std::span<const GrainKick> kicks) override;
  void set_outlet_open(bool open) override;
  // Recomputes gg_, gw_ and friction_ as construction does (use_material()). A spring whose
  // friction goes from 0 to > 0 starts at 0; one above a lower new Coulomb cap is capped by
  // the law at the next step (contact_law.hpp).
  void set_contact_material(double friction, double wall_friction, double restitution) override;
  void advance(double duration_s) override;
  void snapshot(Snapshot& out) const override;
  double time() const override { return double(step_) * dt_; }
  std::uint64_t step() const override { return step_; }
  double time_step() const override { return dt_; }
  std::size_t grain_count() const override { return g_.size(); }
  double max_grain_top() const override;
  int threads_used() const override { return team(); }
  void save_state(std::ostream& out) const override;
  void load_state(std::istream& in) override;

  // For tests and benchmarks.
  void step_once();
  const GrainState& grains() const { return g_; }
  GrainState& grains_mut() { return g_; }
  const PairList& pairs() const { return pairs_; }
  const CellGrid& grid() const { return grid_; }
  double skin() const { return skin_; }
  const DemStats& stats() const { return stats_; }
  void rebuild_lists(bool sort);
  void compute_forces();  // one force evaluation at the current state (advances the springs)
  double max_overlap_fraction() const;
  void set_parallel_min_grains(std::size_t n) { parallel_min_grains_ = n; }  // tests, benchmarks
  bool plate_friction_on() const { return plate_; }  // false: the step is the one without plate friction
  const PairMaterial& grain_grain() const { return gg_; }
  const PairMaterial& grain_wall() const { return gw_; }
  bool friction_on() const { return friction_; }  // false: no tangential springs, no rotation

 private:
  // Out of line, as when it held an OpenMP region: a profile names it (bench/small_scenes.sh).
  template <bool Plate>
  [[gnu::noinline]] void drift_and_kick();
  template <bool Friction>
  void pair_forces();
  template <bool Friction, bool Plate>
  void gather_and_kick(bool kick);
  template <bool Plate>
  void step_passes();
  template <class Range>
  double over_grains(std::size_t n, Range range) const;
  void use_material();  // gg_, gw_, friction_ from scene_.material: construction and set_contact_material
  void recycle();
  void check_sanity() const;
  [[noreturn]] void blow_up(const std::string& what, const std::string& cause) const;

  Scene scene_;
  int threads_;
  std::size_t parallel_min_grains_ = kParallelMinGrains;
  int team() const { return g_.size() >= parallel_min_grains_ ? threads_ : 1; }  // threads of a pass
  double dt_, g_star_, skin_;
  bool friction_;  // mu > 0 anywhere: tangential springs and rotation are modelled
  // Plate friction (physics.md §3.1), per half kick: the speed it may take, h mu_p g cos(tilt),
  // and the spin it may take times r, h (4/3) mu_s g cos(tilt). plate_ false: none of it runs.
  bool plate_ = false;
  double plate_dv_ = 0, plate_dw_r_ = 0;
  PairMaterial gg_, gw_;
  std::vector<Segment> walls_;
  std::vector<std::uint8_t> wall_on_;
  bool outlet_open_ = false;
  CellGrid grid_;
  GrainState g_;
  PairList pairs_;
  WallList walls_list_;
  NeighborBuilder builder_;
  std::vector<std::uint32_t> queue_;  // ids waiting to re-enter at the top (FIFO)
  std::uint64_t step_ = 0;
  std::uint64_t builds_since_sort_ = 0;
  bool need_build_ = true;
  double max_disp2_ = 0;
  BlowUpLimits limits_;               // physics.md §4, shared with the Box2D engine
  std::int64_t recycle_every_, sanity_every_;
  DemStats stats_;
  std::vector<std::uint32_t> index_of_id_;
  ReentryNeighbours near_;  // recycling: the grains near the re-entry heights
};

}  // namespace hopper

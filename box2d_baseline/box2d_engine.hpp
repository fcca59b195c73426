// The Box2D rigid-body baseline (physics.md §7): the same hopper scene, walls and recycling
// as the DEM engine, with Box2D 2.4 circles instead of Hertz contacts. A qualitative
// cross-check of flow patterns and clogging, not of forces.
//
// Units. Box2D is tuned for bodies of 0.1-10 m, so lengths are multiplied by
// s = scene.box2d.length_scale inside Box2D, and g* is kept numerically (Froude
// similarity). Then every time scales by sqrt(s) and every velocity by sqrt(s):
//   x_b2 = s x,  t_b2 = sqrt(s) t,  v_b2 = sqrt(s) v,  omega_b2 = omega / sqrt(s),
//   a_b2 = a (so gravity is (0, -g*) in both); a physical step dt is a Box2D step
//   sqrt(s) dt (split into `substeps` world steps).
// Masses: Box2D density 1 per grain material (mass_b2 = k m with k = s^2/(rho T)),
// so forces are F = F_b2 / k. Everything the Simulator interface returns is SI.
// The problem is Froude-invariant, so only Box2D's fixed absolute tolerances break
// scale invariance: overlaps below b2_linearSlop = 0.005 units are never corrected
// (5/s of a 1 mm radius), the fat-AABB margin b2_aabbExtension = 0.1 units sets the
// broad-phase cost, and b2_maxTranslation = 2 units per world step caps speeds.
// They bound the usable scale range below (tests/engines measure it).
//
// Restitution threshold. Box2D 2.4.1 makes impacts slower than a per-fixture
// restitutionThreshold (default 1 Box2D unit/s, i.e. 1/sqrt(s) m/s physical: scale
// dependent) perfectly inelastic, to keep resting stacks quiet. Here it is set in
// physical units, kRestitutionThresholdFroude sqrt(g* d_S), the same at every scale.
// Softer impacts than that do not bounce: unlike the DEM engine, whose restitution
// is e at every speed.
//
// Other differences from the DEM engine: contacts are rigid and not speculative (a
// contact acts once shapes overlap, so a grain penetrates by up to its approach speed
// x dt before it is pushed out); the sequential-impulse solver gives one of the many
// statically admissible force distributions of a pile, after a finite number of
// iterations, so force chains are not comparable; Box2D's state is single precision.
//
// Plate friction (plate.friction, plate.spin_friction; physics.md §3.1), the usual way a
// top-down Box2D scene gets floor friction: a b2FrictionJoint from each grain to one static
// ground body, anchored at the grain's centre, maxForce = mu_p m g cos(tilt) and maxTorque =
// (2/3) mu_s m g cos(tilt) r in Box2D units (k m, s r: forces x k, torques x k s). Created
// with the grain's body, destroyed with it; a disabled (queued) grain's joint is inactive.
// Off (no ground body, no joints) when both coefficients are 0.
//
// Recycling as in the DEM engine: every recycle.check_interval_s a grain with y < 0
// is moved to y + H (x and velocity kept, free_spot_x moves it sideways); if no spot
// is free its body is disabled (active = 0, frozen below the hopper) and it waits in
// a FIFO queue. Its generation grows by one when it re-enters.
#pragma once
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "core/blow_up_limits.hpp"
#include "core/recycle.hpp"
#include "core/scene.hpp"
#include "core/simulator.hpp"

class b2World;
class b2Body;
class b2ContactListener;

namespace hopper {

// length_scale values that tests/engines verified; outside them the engine refuses
// the scene. Below 50 uncorrected overlaps (b2_linearSlop / (s r)) may exceed 10 %
// of a 1 mm radius and the fat-AABB margin spans several grains, so the broad phase
// reports tens of candidate pairs per grain (s = 20: 4x, s = 10: 20x slower; s = 5
// did not finish a 300-grain pour in 100 s). Above 2000 the per-step translation
// cap (below) comes within a factor 3 of the free-fall speed of the default hopper
// at the default dt, and the broad phase slows again. Fastest near s = 300.
inline constexpr double kBox2dMinLengthScale = 50;
inline constexpr double kBox2dMaxLengthScale = 2000;
// Box2D caps a body's translation per world step at b2_maxTranslation = 2 units,
// i.e. at 2 substeps / (s dt) m/s physical. The scene is refused unless that cap is
// at least this many times the free-fall speed over the domain height.
inline constexpr double kTranslationCapMargin = 2;
// Normal impact speed below which Box2D does not bounce, in units of sqrt(g* d_S)
// (0.0195 m/s for the defaults: 13 x the speed gravity adds in a 5e-4 s step, so
// resting contacts stay quiet).
inline constexpr double kRestitutionThresholdFroude = 0.25;

class Box2dEngine final : public Simulator {
 public:
  // Throws SceneError when the [box2d] parameters are outside the tested range.
  explicit Box2dEngine(const Scene& scene);
  ~Box2dEngine() override;
  Box2dEngine(const Box2dEngine&) = delete;
  Box2dEngine& operator=(const Box2dEngine&) = delete;

  std::string engine_name() const override { return "box2d"; }
  void add_grains(std::span<const GrainSpec> grains) override;
  void remove_grains(std::span<const std::uint32_t> ids, RemoveMode mode) override;
  void kick_grains(std::span<const GrainKick> kicks) override;
  void set_outlet_open(bool open) override;
  // Every fixture (grains, walls) and every live contact, from the next step on.
  void set_contact_material(double friction, double wall_friction, double restitution) override;
  void advance(double duration_s) override;
  void snapshot(Snapshot& out) const override;
  double time() const override { return double(step_) * dt_; }
  std::uint64_t step() const override { return step_; }
  double time_step() const override { return dt_; }
  std::size_t grain_count() const override { return grains_.size(); }
  double max_grain_top() const override;
  // Box2D's float state is written bit-exactly; its warm-start impulses (the
  // contact cache) cannot be set through the API, so a loaded run restarts its
  // contacts cold and continues close to, not bit-identical with, the saved one.
  void save_state(std::ostream& out) const override;
  void load_state(std::istream& in) override;

  // For tests and benchmarks.
  std::size_t queued() const { return queue_.size(); }
  std::uint64_t recycled_total() const { return recycled_total_; }
  struct MaterialInUse {  // one fixture's or live contact's
    bool wall, contact;
    float friction, restitution;
  };
  std::vector<MaterialInUse> materials_in_use() const;

 private:
  struct Grain {
    b2Body* body = nullptr;
    double radius = 0, mass = 0;  // SI
    std::uint32_t generation = 0;
    std::uint8_t species = 0;
    bool active = true;
    double tx = 0, ty = 0, tvx = 0, tvy = 0, tomega = 0;  // queued: where it re-enters (SI)
  };

  void build_walls();
  b2Body* create_body(double x, double y, double angle, double vx, double vy, double omega, double radius,
                      double mass, std::uint32_t id);
  void world_step();
  void recycle();
  void check_sanity() const;
  [[noreturn]] void blow_up(const std::string& what) const;

  Scene scene_;
  double s_, sqrt_s_, mass_k_;  // length scale, sqrt(s), Box2D mass per kg
  double dt_;                   // physical step, s
  float dt_sub_b2_;             // one world.Step, Box2D time
  int substeps_, vel_iters_, pos_iters_;
  float restitution_threshold_b2_;
  std::unique_ptr<b2ContactListener> listener_;
  std::unique_ptr<b2World> world_;
  b2Body* walls_ = nullptr;
  b2Body* plate_ = nullptr;       // plate friction on (physics.md §3.1): the ground of every grain's friction joint
  bool outlet_open_ = false;
  std::vector<Grain> grains_;     // index = id
  std::deque<std::uint32_t> queue_;  // ids waiting to re-enter at the top (FIFO)
  std::uint64_t step_ = 0, recycled_total_ = 0;
  std::int64_t recycle_every_, sanity_every_;
  ReentryNeighbours near_;        // recycling: the grains near the re-entry heights
  BlowUpLimits limits_;           // physics.md §4, shared with the DEM engine (core/blow_up_limits.hpp)
};

std::unique_ptr<Simulator> make_box2d_engine(const Scene& scene);

}  // namespace hopper

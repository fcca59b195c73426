#include "box2d_engine.hpp"
#include "box2d_state_check.hpp"

#include <box2d/box2d.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/binary_io.hpp"
#include "core/hopper_walls.hpp"
#include "core/material.hpp"
#include "core/recycle.hpp"
#include "core/scene_reader.hpp"

namespace hopper {
namespace {

constexpr char kMagic[] = "B2DSTATE";
constexpr std::uint32_t kStateVersion = 1;
constexpr std::uintptr_t kWallTag = 0;  // fixture user data: 0 = wall, id + 1 = grain

// Box2D mixes friction as sqrt(mu_a mu_b), which cannot give a grain-wall value
// independent of the grain-grain one (nor any wall friction when mu = 0). Each
// contact gets the scene's value when it starts touching, before it is solved.
class FrictionListener final : public b2ContactListener {
 public:
  FrictionListener(float mu, float mu_wall) : mu_(mu), mu_wall_(mu_wall) {}
  void set(float mu, float mu_wall) { mu_ = mu, mu_wall_ = mu_wall; }
  static bool wall(b2Contact* c) {
    return c->GetFixtureA()->GetUserData().pointer == kWallTag || c->GetFixtureB()->GetUserData().pointer == kWallTag;
  }
  void BeginContact(b2Contact* c) override { c->SetFriction(wall(c) ? mu_wall_ : mu_); }

 private:
  float mu_, mu_wall_;
};

std::int64_t steps_per(double interval, double dt) {
  return std::max<std::int64_t>(1, std::llround(interval / dt));
}

}  // namespace

Box2dEngine::Box2dEngine(const Scene& scene) : scene_(scene) {
  const auto& b = scene_.box2d;
  auto refuse = [&](std::string_view key, const std::string& what) {
    throw SceneError(fmt::format("{}: box2d.{}: {}", scene_.source.empty() ? "scene" : scene_.source, key, what));
  };
  if (!(b.length_scale >= kBox2dMinLengthScale && b.length_scale <= kBox2dMaxLengthScale))
    refuse("length_scale", fmt::format("{:g} is outside the range the Box2D baseline was tested for [{:g}, {:g}] "
                                       "(below: Box2D's fixed contact slop and broad-phase margin are too large for "
                                       "a grain; above: its per-step translation cap)",
                                       b.length_scale, kBox2dMinLengthScale, kBox2dMaxLengthScale));
  if (!(b.dt_s > 0)) refuse("dt_s", "must be positive");
  for (auto [key, v] : {std::pair<std::string_view, double>{"substeps", double(b.substeps)},
                        {"velocity_iterations", double(b.velocity_iterations)},
                        {"position_iterations", double(b.position_iterations)}})
    if (!(v >= 1) || v != std::floor(v) || v > 1e6) refuse(key, fmt::format("{:g} must be a whole number >= 1", v));

  s_ = b.length_scale;
  sqrt_s_ = std::sqrt(s_);
  // Box2D density 1 for the grain material keeps Box2D masses O(s^2 d^2), near 1.
  mass_k_ = s_ * s_ / (scene_.grains.density_kg_m3 * scene_.hopper.thickness_m);
  dt_ = b.dt_s;
  substeps_ = int(b.substeps);
  vel_iters_ = int(b.velocity_iterations);
  pos_iters_ = int(b.position_iterations);
  dt_sub_b2_ = float(dt_ * sqrt_s_ / substeps_);
  const double g = scene_.gravity.effective();
  restitution_threshold_b2_ =
      float(kRestitutionThresholdFroude * std::sqrt(g * scene_.grains.small_diameter_m) * sqrt_s_);

  listener_ = std::make_unique<FrictionListener>(float(scene_.material.friction),
                                                 float(scene_.material.wall_friction));
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, float(-g)));
  world_->SetAllowSleeping(false);     // a sleeping grain would not feel the outlet open
  world_->SetContinuousPhysics(true);  // time of impact against the static walls: no tunnelling
  world_->SetContactListener(listener_.get());
  build_walls();
  if (scene_.plate.on()) {
    b2BodyDef ground;  // static, at the origin, no fixtures: only the grains' friction joints
    plate_ = world_->CreateBody(&ground);
  }

  recycle_every_ = steps_per(scene_.recycle.check_interval_s, dt_);
  sanity_every_ = steps_per(scene_.safety.check_interval_s, dt_);

  limits_ = blow_up_limits(scene_);
  const double v_fall = impact_speed(scene_);  // free fall over the domain height, m/s
  const double v_cap = b2_maxTranslation / (double(dt_sub_b2_) * sqrt_s_);
  if (v_cap < kTranslationCapMargin * v_fall)
    refuse("length_scale", fmt::format("{:g} with dt_s = {:g} s and {} substeps: Box2D caps a grain's speed at "
                                       "{:.3g} m/s (2 units per world step), less than {:g} x the free-fall speed "
                                       "{:.3g} m/s; use a smaller length_scale or dt_s, or more substeps",
                                       s_, dt_, substeps_, v_cap, kTranslationCapMargin, v_fall));

  if (scene_.kind == SceneKind::free) {  // explicit grains, as the DEM engine does
    std::vector<GrainSpec> init;
    for (const auto& gi : scene_.grains_init)
      init.push_back({gi.x_m, gi.y_m, gi.vx_m_s, gi.vy_m_s, gi.omega_rad_s, 0.5 * gi.diameter_m, 0});
    add_grains(init);
  }
}

Box2dEngine::~Box2dEngine() = default;

void Box2dEngine::set_contact_material(double friction, double wall_friction, double restitution) {
  // New bodies (recycled, loaded) and rebuilt walls read scene_.material; the fixtures and
  // contacts that exist now are set here. Box2D copies a contact's friction and restitution
  // into its solver at every step, so a live contact takes the new values at the next one.
  scene_.material.friction = friction;
  scene_.material.wall_friction = wall_friction;
  scene_.material.restitution = restitution;
  const float mu = float(friction), mu_w = float(wall_friction), e = float(restitution);
  static_cast<FrictionListener*>(listener_.get())->set(mu, mu_w);
  for (b2Body* b = world_->GetBodyList(); b; b = b->GetNext())
    for (b2Fixture* f = b->GetFixtureList(); f; f = f->GetNext()) {
      f->SetFriction(f->GetUserData().pointer == kWallTag ? mu_w : mu);
      f->SetRestitution(e);
    }
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    c->SetFriction(FrictionListener::wall(c) ? mu_w : mu);  // not the mix sqrt(mu_a mu_b): see FrictionListener
    c->ResetRestitution();  // max(e_a, e_b) = e
  }
}

std::vector<Box2dEngine::MaterialInUse> Box2dEngine::materials_in_use() const {
  std::vector<MaterialInUse> out;
  for (b2Body* b = world_->GetBodyList(); b; b = b->GetNext())  // unique_ptr: the world is not const here
    for (b2Fixture* f = b->GetFixtureList(); f; f = f->GetNext())
      out.push_back({f->GetUserData().pointer == kWallTag, false, f->GetFriction(), f->GetRestitution()});
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext())
    out.push_back({FrictionListener::wall(c), true, c->GetFriction(), c->GetRestitution()});
  return out;
}

void Box2dEngine::build_walls() {
  if (walls_) world_->DestroyBody(walls_);
  b2BodyDef bd;  // static, at the origin
  walls_ = world_->CreateBody(&bd);
  for (const Segment& w : scene_walls(scene_, outlet_open_)) {
    if (std::hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m) * s_ < 1e-6) continue;  // Box2D refuses zero-length edges
    b2EdgeShape e;
    e.SetTwoSided(b2Vec2(float(w.x0_m * s_), float(w.y0_m * s_)), b2Vec2(float(w.x1_m * s_), float(w.y1_m * s_)));
    // The baffles of physics.md §1 have zero thickness. Box2D gives edges a 0.01-unit skin
    // (b2_polygonRadius), needed only against polygons; against circles it would move
    // the walls inwards by 0.01/s m and narrow the outlet, differently at each scale.
    e.m_radius = 0.0f;
    b2FixtureDef fd;
    fd.shape = &e;
    fd.friction = float(scene_.material.wall_friction);
    fd.restitution = float(scene_.material.restitution);
    fd.restitutionThreshold = restitution_threshold_b2_;
    fd.userData.pointer = kWallTag;
    walls_->CreateFixture(&fd);
  }
}

b2Body* Box2dEngine::create_body(double x, double y, double angle, double vx, double vy, double omega,
                                 double radius, double mass, std::uint32_t id) {
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.position.Set(float(x * s_), float(y * s_));
  bd.angle = float(angle);
  bd.linearVelocity.Set(float(vx * sqrt_s_), float(vy * sqrt_s_));
  bd.angularVelocity = float(omega / sqrt_s_);
  bd.allowSleep = false;
  bd.bullet = false;  // grain-grain tunnelling needs a step displacement ~ r: never at these speeds
  bd.userData.pointer = id + 1;
  b2Body* body = world_->CreateBody(&bd);
  b2CircleShape c;
  c.m_radius = float(radius * s_);
  b2FixtureDef fd;
  fd.shape = &c;
  // Box2D mass = density pi r_b2^2 = k m: the physical mass, in Box2D units.
  fd.density = float(mass * mass_k_ / (std::numbers::pi * (radius * s_) * (radius * s_)));
  fd.friction = float(scene_.material.friction);
  fd.restitution = float(scene_.material.restitution);
  fd.restitutionThreshold = restitution_threshold_b2_;
  fd.userData.pointer = id + 1;
  body->CreateFixture(&fd);
  if (plate_) {  // Coulomb friction on the plate: accelerations are the same in Box2D units
    const double gn = scene_.gravity.normal(), m_b2 = mass * mass_k_;
    b2FrictionJointDef jd;
    jd.bodyA = plate_;
    jd.bodyB = body;
    jd.localAnchorA.SetZero();  // the ground is static: only the anchor on the grain counts
    jd.localAnchorB.SetZero();  // at the centre: the force acts on the centre's velocity only
    jd.collideConnected = false;
    jd.maxForce = float(scene_.plate.friction * m_b2 * gn);
    jd.maxTorque = float(2.0 / 3.0 * scene_.plate.spin() * m_b2 * gn * radius * s_);
    world_->CreateJoint(&jd);
  }
  return body;
}

void Box2dEngine::add_grains(std::span<const GrainSpec> specs) {
  // The contract says new grains do not overlap; a deep overlap would be pushed
  // apart by Box2D's position correction, silently, so one beyond the scene's
  // blow-up limit (safety.max_overlap_fraction of the smaller radius) is refused.
  // Smaller ones are accepted: a settled pile copied from a snapshot overlaps by
  // about b2_linearSlop.
  struct Overlaps final : b2QueryCallback {
    b2Vec2 c;
    float r = 0, frac = 0;
    int hit = -1;
    bool ReportFixture(b2Fixture* f) override {
      if (f->GetUserData().pointer == kWallTag) return true;
      const b2Body* b = f->GetBody();
      const float ro = f->GetShape()->m_radius, rr = r + ro - frac * std::min(r, ro);
      if (b2DistanceSquared(b->GetPosition(), c) < rr * rr) {
        hit = int(f->GetUserData().pointer - 1);
        return false;
      }
      return true;
    }
  };
  for (const GrainSpec& g : specs) {
    // Debian's libbox2d keeps its asserts: a NaN would abort inside the broad phase,
    // before check_sanity could name it, so non-finite input is refused here.
    for (double v : {g.x, g.y, g.vx, g.vy, g.omega, g.radius})
      if (!std::isfinite(v))
        throw std::invalid_argument(fmt::format("box2d: new grain {} has a non-finite value", grains_.size()));
    if (!(g.radius > 0))
      throw std::invalid_argument(fmt::format("box2d: new grain {} has radius {:g}", grains_.size(), g.radius));
    Overlaps q;
    q.c = b2Vec2(float(g.x * s_), float(g.y * s_));
    q.r = float(g.radius * s_);
    q.frac = float(scene_.safety.max_overlap_fraction);
    b2AABB box;
    const float reach = 2.0f * q.r + float(scene_.max_diameter() * s_);
    box.lowerBound = q.c - b2Vec2(reach, reach);
    box.upperBound = q.c + b2Vec2(reach, reach);
    world_->QueryAABB(&q, box);
    if (q.hit >= 0)
      throw std::invalid_argument(fmt::format("box2d: new grain {} at ({:g}, {:g}) mm overlaps grain {}",
                                              grains_.size(), g.x * 1e3, g.y * 1e3, q.hit));
    Grain gr;
    gr.radius = g.radius;
    gr.mass = disk_mass(scene_, g.radius);
    gr.species = g.species;
    const auto id = std::uint32_t(grains_.size());
    gr.body = create_body(g.x, g.y, 0.0, g.vx, g.vy, g.omega, g.radius, gr.mass, id);
    grains_.push_back(gr);
  }
}

void Box2dEngine::set_outlet_open(bool open) {
  if (scene_.kind != SceneKind::hopper || open == outlet_open_) return;
  outlet_open_ = open;
  build_walls();
}

void Box2dEngine::world_step() {
  for (int k = 0; k < substeps_; ++k) world_->Step(dt_sub_b2_, vel_iters_, pos_iters_);
  ++step_;
}

void Box2dEngine::advance(double duration_s) {
  const std::int64_t n = duration_s > 0 ? std::llround(duration_s / dt_) : 0;
  for (std::int64_t i = 0; i < n; ++i) {
    world_step();
    if (scene_.kind == SceneKind::hopper && std::int64_t(step_ % std::uint64_t(recycle_every_)) == 0) recycle();
    if (std::int64_t(step_ % std::uint64_t(sanity_every_)) == 0) check_sanity();
    if ((i + 1) % kStopCheckSteps == 0 && stop_requested()) break;
  }
  check_sanity();  // what a caller sees after advance() has been checked (as the DEM engine)
}

void Box2dEngine::recycle() {
  const double H = scene_.hopper.height_m, W = scene_.hopper.width_m;
  // Take out every grain whose centre is below the bottom; it joins the queue behind
  // those already waiting (FIFO, then id order: the DEM engine's order). Disabling a
  // body destroys its contacts at once (b2Body::SetEnabled), so nothing of its old
  // neighbourhood (warm-start impulses, manifolds) follows it to the top.
  for (std::uint32_t id = 0; id < grains_.size(); ++id) {
    Grain& g = grains_[id];
    if (!g.active) continue;
    const b2Vec2 p = g.body->GetPosition();
    if (p.y >= 0.0f) continue;
    const b2Vec2 v = g.body->GetLinearVelocity();
    g.tx = p.x / s_, g.ty = p.y / s_ + H;
    g.tvx = v.x / sqrt_s_, g.tvy = v.y / sqrt_s_, g.tomega = g.body->GetAngularVelocity() * sqrt_s_;
    g.body->SetEnabled(false);  // frozen below the hopper, velocity kept for re-entry
    g.active = false;
    queue_.push_back(id);
  }
  if (queue_.empty()) return;

  // Each re-enters in queue order, beside the grains near the re-entry heights (core/recycle.hpp).
  double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
  for (auto id : queue_) ylo = std::min(ylo, grains_[id].ty), yhi = std::max(yhi, grains_[id].ty);
  near_.begin(ylo, yhi, scene_.max_diameter());
  for (const Grain& g : grains_)
    if (g.active) near_.add_if_near(g.body->GetPosition().x / s_, g.body->GetPosition().y / s_, g.radius);
  std::deque<std::uint32_t> waiting;
  for (auto id : queue_) {
    Grain& g = grains_[id];
    const auto x = near_.place(g.tx, g.ty, g.radius, 0.0, W);
    if (!x) {
      waiting.push_back(id);  // retried at the next check, in the same order
      continue;
    }
    g.body->SetTransform(b2Vec2(float(*x * s_), float(g.ty * s_)), g.body->GetAngle());
    g.body->SetLinearVelocity(b2Vec2(float(g.tvx * sqrt_s_), float(g.tvy * sqrt_s_)));
    g.body->SetAngularVelocity(float(g.tomega / sqrt_s_));
    g.body->SetEnabled(true);  // new proxies; contacts are found fresh at the next step
    g.active = true;
    ++g.generation;  // a new grain from here on (as in the DEM engine: counted when it re-enters)
    ++recycled_total_;
  }
  queue_.swap(waiting);
}

void Box2dEngine::remove_grains(std::span<const std::uint32_t> ids, RemoveMode mode) {
  const double H = scene_.hopper.height_m;
  for (const std::uint32_t id : reentry_order(ids)) {
    if (id >= grains_.size() || !grains_[id].active) continue;
    Grain& g = grains_[id];
    g.body->SetEnabled(false);  // its contacts go with it
    g.active = false;
    if (mode == RemoveMode::reenter) {  // at rest, just below the top (as the DEM engine)
      g.tx = g.body->GetPosition().x / s_, g.ty = H - g.radius;
      g.tvx = g.tvy = g.tomega = 0;
      queue_.push_back(id);
    }
  }
}

void Box2dEngine::kick_grains(std::span<const GrainKick> kicks) {
  for (const GrainKick& q : kicks) {
    if (q.id >= grains_.size() || !grains_[q.id].active) continue;
    b2Body* b = grains_[q.id].body;
    b->SetLinearVelocity(b2Vec2(float(q.vx * sqrt_s_), float(q.vy * sqrt_s_)));
    b->SetAngularVelocity(float(q.omega / sqrt_s_));
    b->SetAwake(true);
  }
}

void Box2dEngine::blow_up(const std::string& what) const {
  throw SimulationError(fmt::format(
      "box2d: step {} (t = {:.6g} s): {}. Likely cause: box2d.dt_s = {:g} s too large for this "
      "scene (try a smaller dt_s or more substeps), or grains inserted overlapping a wall.",
      step_, time(), what, dt_));
}

void Box2dEngine::check_sanity() const {
  for (std::uint32_t id = 0; id < grains_.size(); ++id) {
    const Grain& g = grains_[id];
    if (!g.active) continue;
    const b2Vec2 p = g.body->GetPosition(), v = g.body->GetLinearVelocity();
    const double x = p.x / s_, y = p.y / s_, vx = v.x / sqrt_s_, vy = v.y / sqrt_s_;
    const BlowUp b = limits_.check(x, y, vx, vy, g.body->GetAngularVelocity() * sqrt_s_);
    if (b != BlowUp::none) blow_up(limits_.describe(b, id, x, y, vx, vy));
  }
}

void Box2dEngine::snapshot(Snapshot& out) const {
  const std::size_t n = grains_.size();
  out.time_s = time();
  out.step = step_;
  out.outlet_open = outlet_open_;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Grain& g = grains_[i];
    const b2Vec2 p = g.body->GetPosition(), v = g.body->GetLinearVelocity();
    out.id[i] = std::uint32_t(i);
    out.generation[i] = g.generation;
    out.species[i] = g.species;
    out.active[i] = g.active;
    out.x[i] = p.x / s_, out.y[i] = p.y / s_;
    out.vx[i] = v.x / sqrt_s_, out.vy[i] = v.y / sqrt_s_;
    out.omega[i] = g.body->GetAngularVelocity() * sqrt_s_;
    out.radius[i] = g.radius;
    out.mass[i] = g.mass;
    out.fx[i] = out.fy[i] = out.f_sum[i] = out.f_grain_sum[i] = 0;
    out.n_grain_contacts[i] = 0;
  }
  // Contact forces of the last world step: the accumulated normal and friction
  // impulses over that (sub)step's duration. Box2D applies P = Jn n + Jt t to body B
  // and -P to A, with n the manifold normal from A to B and t = cross(n, 1).
  // F = F_b2 / k (Froude scaling keeps accelerations, so F_b2 = k m a).
  const double to_newton = 1.0 / (double(dt_sub_b2_) * mass_k_);
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (!c->IsTouching() || !c->IsEnabled()) continue;
    const b2Manifold* m = c->GetManifold();
    b2WorldManifold wm;
    c->GetWorldManifold(&wm);
    const double nx = wm.normal.x, ny = wm.normal.y, tx = ny, ty = -nx;
    double px = 0, py = 0;
    for (int k = 0; k < m->pointCount; ++k) {
      const double jn = m->points[k].normalImpulse, jt = m->points[k].tangentImpulse;
      px += jn * nx + jt * tx, py += jn * ny + jt * ty;
    }
    const double fx = px * to_newton, fy = py * to_newton, f = std::hypot(fx, fy);
    const std::uintptr_t a = c->GetFixtureA()->GetUserData().pointer, b = c->GetFixtureB()->GetUserData().pointer;
    if (b != kWallTag) out.fx[b - 1] += fx, out.fy[b - 1] += fy, out.f_sum[b - 1] += f;
    if (a != kWallTag) out.fx[a - 1] -= fx, out.fy[a - 1] -= fy, out.f_sum[a - 1] += f;
    if (a != kWallTag && b != kWallTag)  // a grain-grain contact (the force map's default scalar)
      out.f_grain_sum[a - 1] += f, out.f_grain_sum[b - 1] += f, ++out.n_grain_contacts[a - 1], ++out.n_grain_contacts[b - 1];
  }
}

double Box2dEngine::max_grain_top() const {
  double top = -std::numeric_limits<double>::infinity();
  for (const Grain& g : grains_)
    if (g.active) top = std::max(top, g.body->GetPosition().y / s_ + g.radius);
  return top;
}

void Box2dEngine::save_state(std::ostream& o) const {
  o.write(kMagic, 8);
  bin::put(o, kStateVersion);
  bin::put(o, s_);
  bin::put(o, dt_);
  bin::put(o, step_);
  bin::put(o, time());
  bin::put(o, std::uint8_t(outlet_open_));
  bin::put(o, recycled_total_);
  bin::put(o, 0.0);  // was the largest initial speed; the limits are the scene's now (file version 1 kept)
  bin::put(o, std::uint64_t(grains_.size()));
  for (std::uint32_t id = 0; id < grains_.size(); ++id) {
    const Grain& g = grains_[id];
    bin::put(o, id);
    bin::put(o, g.generation);
    bin::put(o, g.species);
    bin::put(o, std::uint8_t(g.active));
    bin::put(o, g.radius);
    bin::put(o, g.mass);
    // Box2D's own floats, so a load restores the body state bit for bit.
    const b2Vec2 p = g.body->GetPosition(), v = g.body->GetLinearVelocity();
    for (float f : {p.x, p.y, g.body->GetAngle(), v.x, v.y, g.body->GetAngularVelocity()}) bin::put(o, f);
    for (double d : {g.tx, g.ty, g.tvx, g.tvy, g.tomega}) bin::put(o, d);
  }
  bin::put_vec(o, std::vector<std::uint32_t>(queue_.begin(), queue_.end()));
  if (!o) throw std::runtime_error("box2d: writing the state failed");
}

void Box2dEngine::load_state(std::istream& in) {
  bin::expect_magic(in, kMagic);
  std::uint32_t version = 0;
  bin::get(in, version);
  if (version != kStateVersion)
    throw std::runtime_error(fmt::format("box2d state version {} (this build reads {})", version, kStateVersion));
  double s = 0, dt = 0, t = 0;
  bin::get(in, s);
  bin::get(in, dt);
  // The body state is in Box2D units and the time is counted in steps: both must match.
  if (s != s_ || dt != dt_)
    throw std::runtime_error(fmt::format("box2d state was saved with length_scale {:g}, dt_s {:g}; this scene has "
                                         "{:g}, {:g}",
                                         s, dt, s_, dt_));
  std::uint64_t step = 0, recycled = 0, n = 0;
  std::uint8_t open = 0;
  double unused = 0;
  bin::get(in, step);
  bin::get(in, t);
  bin::get(in, open);
  bin::get(in, recycled);
  bin::get(in, unused);
  bin::get(in, n);
  if (n > (std::uint64_t(1) << 32)) throw std::runtime_error("box2d state is corrupt (grain count)");
  bin::require_records(in, n, kBox2dGrainRecordBytes, "box2d grains");  // before allocating n records
  Box2dStateCheck check(scene_, s_, n);

  struct Loaded {
    Grain g;
    float st[6];
  };
  std::vector<Loaded> loaded(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    Loaded& L = loaded[i];
    std::uint32_t id = 0;
    std::uint8_t active = 0;
    bin::get(in, id);
    if (id != i) throw std::runtime_error("box2d state is corrupt (grain ids out of order)");
    bin::get(in, L.g.generation);
    bin::get(in, L.g.species);
    bin::get(in, active);
    L.g.active = active != 0;
    bin::get(in, L.g.radius);
    bin::get(in, L.g.mass);
    for (float& f : L.st) bin::get(in, f);
    for (double* d : {&L.g.tx, &L.g.ty, &L.g.tvx, &L.g.tvy, &L.g.tomega}) bin::get(in, *d);
    check.grain(i, L.g.radius, L.g.mass, L.g.species, active, L.st, {L.g.tx, L.g.ty, L.g.tvx, L.g.tvy, L.g.tomega});
  }
  std::vector<std::uint32_t> queue;
  bin::get_vec(in, queue);
  check.finish(queue);

  // Everything read: replace the grains.
  for (Grain& g : grains_) world_->DestroyBody(g.body);
  grains_.clear();
  for (std::uint32_t id = 0; id < n; ++id) {
    Loaded& L = loaded[id];
    b2Body* b = create_body(0, 0, 0, 0, 0, 0, L.g.radius, L.g.mass, id);
    // Set Box2D's floats directly (create_body would round them through SI doubles).
    b->SetTransform(b2Vec2(L.st[0], L.st[1]), L.st[2]);
    b->SetLinearVelocity(b2Vec2(L.st[3], L.st[4]));
    b->SetAngularVelocity(L.st[5]);
    if (!L.g.active) b->SetEnabled(false);
    L.g.body = b;
    grains_.push_back(L.g);
  }
  queue_.assign(queue.begin(), queue.end());
  step_ = step;
  recycled_total_ = recycled;
  set_outlet_open(open != 0);
  (void)t;  // time() = step * dt; t is stored for readers of the file
}

std::unique_ptr<Simulator> make_box2d_engine(const Scene& scene) { return std::make_unique<Box2dEngine>(scene); }

}  // namespace hopper

// Validation of a Box2D state read from a file (pile or checkpoint), before any body is
// made from it: a NaN position or an absurd radius would reach Box2D's broad phase, which
// trusts its input. Failures throw std::runtime_error; the protocol adds the file's path.
#pragma once
#include <cstdint>
#include <vector>

#include "core/scene.hpp"

namespace hopper {

// Bytes of one grain record in the state file (Box2dEngine::save_state): id, generation,
// species, active, radius, mass, six Box2D floats, five doubles of the re-entry target.
inline constexpr std::uint64_t kBox2dGrainRecordBytes = 4 + 4 + 1 + 1 + 8 + 8 + 6 * 4 + 5 * 8;

class Box2dStateCheck {
 public:
  Box2dStateCheck(const Scene& scene, double length_scale, std::uint64_t grain_count);
  // One grain as read: body = Box2D position x, y, angle, velocity x, y, angular velocity;
  // target = re-entry x, y (m), vx, vy (m/s), omega (rad/s).
  void grain(std::uint64_t id, double radius_m, double mass_kg, std::uint8_t species, std::uint8_t active,
             const float (&body)[6], const double (&target)[5]);
  // After all grains: the recycling queue names inactive grains, each once (an inactive
  // grain not in it was removed for good); no overlaps.
  void finish(const std::vector<std::uint32_t>& queue) const;

 private:
  const Scene& scene_;
  double s_, r_lo_, r_hi_;
  std::vector<double> x_, y_, r_;  // SI, active grains only
  std::vector<std::uint8_t> active_;
};

}  // namespace hopper

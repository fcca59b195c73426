// The DEM engine's state file: every array it holds (grains, springs, lists, recycling
// queue, step counter), so a pile reloaded continues bit-identically.
#include "dem_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/binary_io.hpp"
#include "core/hopper_walls.hpp"
#include "dem_state_check.hpp"

namespace hopper {

namespace {
constexpr const char* kMagic = "HOPPER-DEM-STATE-1";
}

void DemEngine::save_state(std::ostream& o) const {
  o.write(kMagic, std::streamsize(std::char_traits<char>::length(kMagic)));
  bin::put(o, std::uint64_t(g_.size()));
  g_.for_each_array([&](const auto& v) { bin::put_vec(o, v); });
  for (const auto* v : {&pairs_.i, &pairs_.j, &pairs_.gather_start, &pairs_.gather_entry}) bin::put_vec(o, *v);
  for (const auto* v : {&pairs_.xi, &pairs_.fx, &pairs_.fy, &pairs_.ft}) bin::put_vec(o, *v);
  bin::put_vec(o, walls_list_.start), bin::put_vec(o, walls_list_.wall);
  bin::put_vec(o, walls_list_.xi), bin::put_vec(o, walls_list_.fx), bin::put_vec(o, walls_list_.fy);
  bin::put_vec(o, queue_);
  bin::put(o, step_), bin::put(o, builds_since_sort_), bin::put(o, std::uint8_t(need_build_)),
      bin::put(o, std::uint8_t(outlet_open_)), bin::put(o, max_disp2_), bin::put(o, stats_);
}

void DemEngine::load_state(std::istream& in) {
  bin::expect_magic(in, kMagic);
  std::uint64_t n = 0;
  bin::get(in, n);
  g_.for_each_array([&](auto& v) { bin::get_vec(in, v); });
  if (g_.size() != n) throw std::runtime_error("state file is corrupt (grain count)");
  for (auto* v : {&pairs_.i, &pairs_.j, &pairs_.gather_start, &pairs_.gather_entry}) bin::get_vec(in, *v);
  for (auto* v : {&pairs_.xi, &pairs_.fx, &pairs_.fy, &pairs_.ft}) bin::get_vec(in, *v);
  bin::get_vec(in, walls_list_.start), bin::get_vec(in, walls_list_.wall);
  bin::get_vec(in, walls_list_.xi), bin::get_vec(in, walls_list_.fx), bin::get_vec(in, walls_list_.fy);
  bin::get_vec(in, queue_);
  std::uint8_t nb = 0, op = 0;
  bin::get(in, step_), bin::get(in, builds_since_sort_), bin::get(in, nb), bin::get(in, op), bin::get(in, max_disp2_),
      bin::get(in, stats_);
  need_build_ = nb != 0;
  if ((op != 0) != outlet_open_) {  // walls follow the outlet; the lists saved above already match them
    outlet_open_ = op != 0;
    walls_ = scene_walls(scene_, outlet_open_);
    wall_on_.assign(walls_.size(), 1);
  }
  check_dem_state(scene_, g_, pairs_, walls_list_, walls_.size(), queue_,
                  {step_, builds_since_sort_, need_build_, max_disp2_});
  index_of_id_.resize(n);
  for (std::size_t k = 0; k < n; ++k) index_of_id_[g_.id[k]] = std::uint32_t(k);
}

}  // namespace hopper

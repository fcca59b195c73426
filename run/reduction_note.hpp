// What a run of a documented reduction says (core/scene.hpp Scene::Reduction; README
// "Scenes"): at its start and in `hopper check`, what it reduces and the bias measured for
// it; at its end, that bias beside the run's own error bar, so a number of a reduced setting
// is never read without it.
#pragma once
#include <string>

#include "core/scene.hpp"
#include "io/results_record.hpp"

namespace hopper {

// The scene's reduction as results.json records it.
ReductionInfo reduction_info(const Scene::Reduction& r);

// "reduced setting of data/scenes/paper.toml (fill.fill_height_mm: 425 -> 175, ...): measured
// bias of outlet_flow.flow_rate -13.1 to -10.5 % (...); see data/validation/REPORT.md".
std::string reduction_line(const ReductionInfo& r);

// The end of a run: the measured bias against this run's value and error bar of the
// quantity it was measured on ("" when the results are not of a reduction).
std::string reduction_beside_error(const Results& r);

}  // namespace hopper

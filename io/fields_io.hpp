// fields.bin, a run's time-averaged field arrays (measure/fields.hpp computes them): raw
// little-endian float64 arrays of nx * ny cells (row-major, iy = 0 at the bottom), one
// after another, beside results.json; the layout is in results.json's
// measurements.fields.extra ({"file", "nx", "ny", "x0_mm", "y0_mm", "cell_mm", "arrays"}, and
// "force_scalar": which per-grain scalar force_mS_gstar averages, absent before issue 18).
// Written and read only here. A results.json copied without its fields.bin is still a
// run: `hopper compare` then says "fields.bin missing beside ..." and compares the rest.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "io/results_record.hpp"

namespace hopper {

struct FieldSet {
  int nx = 0, ny = 0;
  double x0_mm = 0, y0_mm = 0, cell_mm = 0;
  std::vector<std::string> names;
  std::vector<std::vector<double>> arrays;  // names.size() arrays of nx * ny
};

// The arrays in order, each nx * ny (the caller's layout goes into the extra).
void write_fields_file(const std::string& path, const std::vector<const std::vector<double>*>& arrays);

// The sidecar a "fields" measurement names (dir / extra.file); "" when it names none.
std::filesystem::path fields_file(const Measurement& fields, const std::filesystem::path& dir);

// The force map's per-grain scalar a fields measurement names (extra.force_scalar):
// "mean_grain_contact" or "sum_all_contacts"; results written before issue 18 have no such
// key and summed every contact: "sum_all_contacts".
std::string field_force_scalar(const Measurement& fields);

// Reads dir/extra.file; throws InputError naming the file when it is missing, its extra is
// malformed or its size is not arrays * nx * ny * 8 bytes.
FieldSet read_field_set(const Measurement& fields, const std::filesystem::path& dir);

}  // namespace hopper

#include "io/fields_io.hpp"

#include <fmt/format.h>

#include <bit>
#include <fstream>

#include "core/input_error.hpp"
#include "io/atomic_file.hpp"

namespace hopper {

static_assert(std::endian::native == std::endian::little, "fields.bin is little-endian float64");

void write_fields_file(const std::string& path, const std::vector<const std::vector<double>*>& arrays) {
  write_atomic(
      path,
      [&](std::ostream& o) {
        for (const auto* v : arrays)
          o.write(reinterpret_cast<const char*>(v->data()), std::streamsize(v->size() * sizeof(double)));
      },
      true);
}

std::filesystem::path fields_file(const Measurement& fields, const std::filesystem::path& dir) {
  const auto& e = fields.extra;
  if (!e.contains("file") || !e["file"].is_string() || e["file"].get<std::string>().empty()) return {};
  return dir / e["file"].get<std::string>();
}

std::string field_force_scalar(const Measurement& fields) {
  const auto& e = fields.extra;
  if (e.contains("force_scalar") && e["force_scalar"].is_string()) return e["force_scalar"].get<std::string>();
  return "sum_all_contacts";
}

FieldSet read_field_set(const Measurement& fields, const std::filesystem::path& dir) {
  const auto& e = fields.extra;
  const std::string where = (dir / "results.json").string();
  FieldSet f;
  try {
    const std::string file = e.at("file").get<std::string>();
    f.nx = e.at("nx").get<int>(), f.ny = e.at("ny").get<int>();
    f.x0_mm = e.at("x0_mm").get<double>(), f.y0_mm = e.at("y0_mm").get<double>();
    f.cell_mm = e.at("cell_mm").get<double>();
    f.names = e.at("arrays").get<std::vector<std::string>>();
    if (f.nx <= 0 || f.ny <= 0)
      throw InputError(fmt::format("{}: fields.extra: nx, ny must be > 0, got {} x {}", where, f.nx, f.ny));
    const std::filesystem::path path = dir / file;
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw InputError(
          fmt::format("{}: cannot open the fields file (named by fields.extra.file in {})", path.string(), where));
    const std::size_t cells = std::size_t(f.nx) * std::size_t(f.ny);
    const std::uintmax_t want = cells * f.names.size() * sizeof(double);
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec || size != want)
      throw InputError(fmt::format("{}: {} bytes, expected {} ({} arrays of {} x {} float64)", path.string(),
                                   ec ? 0 : size, want, f.names.size(), f.nx, f.ny));
    for (std::size_t k = 0; k < f.names.size(); ++k) {
      std::vector<double> v(cells);
      in.read(reinterpret_cast<char*>(v.data()), std::streamsize(cells * sizeof(double)));
      if (!in) throw InputError(fmt::format("{}: cannot read array {}", path.string(), f.names[k]));
      f.arrays.push_back(std::move(v));
    }
  } catch (const nlohmann::json::exception& x) {
    throw InputError(fmt::format("{}: measurements.fields.extra: {} (needs file, nx, ny, x0_mm, y0_mm, cell_mm, "
                                 "arrays)",
                                 where, x.what()));
  }
  return f;
}

}  // namespace hopper

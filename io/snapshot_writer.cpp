#include "snapshot_writer.hpp"

#include <fmt/format.h>

#include <fstream>
#include <ostream>
#include <stdexcept>

#include "atomic_file.hpp"

namespace hopper {

void write_snapshot_csv(const std::string& path, const Snapshot& s) {
  write_atomic(path, [&](std::ostream& o) {
    o << fmt::format("# t_s = {:.9g}, step = {}\n", s.time_s, s.step);
    o << "id,generation,species,active,x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm,mass_kg,fx_N,fy_N,"
         "f_sum_N\n";
    for (std::size_t k = 0; k < s.size(); ++k)
      o << fmt::format("{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", s.id[k],
                       s.generation[k], int(s.species[k]), int(s.active[k]), s.x[k] * 1e3, s.y[k] * 1e3, s.vx[k],
                       s.vy[k], s.omega[k], 2e3 * s.radius[k], s.mass[k], s.fx[k], s.fy[k], s.f_sum[k]);
  });
}

void write_snapshot_vtp(const std::string& path, const Snapshot& s) {
  write_atomic(path, [&](std::ostream& o) {
    const std::size_t n = s.size();
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << fmt::format("<!-- t_s = {:.9g}, step = {}; lengths in m -->\n", s.time_s, s.step)
      << "<PolyData>\n"
      << fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\">\n", n, n)
      << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << fmt::format("{:.9g} {:.9g} 0\n", s.x[k], s.y[k]);
    o << "</DataArray></Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << k << '\n';
    o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << k + 1 << '\n';
    o << "</DataArray>\n</Verts>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    auto scalar = [&](const char* name, const char* type, auto get) {
      o << fmt::format("<DataArray type=\"{}\" Name=\"{}\" format=\"ascii\">\n", type, name);
      for (std::size_t k = 0; k < n; ++k) o << get(k) << '\n';
      o << "</DataArray>\n";
    };
    scalar("id", "UInt32", [&](std::size_t k) { return s.id[k]; });
    scalar("species", "UInt8", [&](std::size_t k) { return int(s.species[k]); });
    scalar("radius", "Float64", [&](std::size_t k) { return fmt::format("{:.9g}", s.radius[k]); });
    scalar("omega", "Float64", [&](std::size_t k) { return fmt::format("{:.9g}", s.omega[k]); });
    scalar("f_sum", "Float64", [&](std::size_t k) { return fmt::format("{:.9g}", s.f_sum[k]); });
    o << "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << fmt::format("{:.9g} {:.9g} 0\n", s.vx[k], s.vy[k]);
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"contact_force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) o << fmt::format("{:.9g} {:.9g} 0\n", s.fx[k], s.fy[k]);
    o << "</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  });
}

void write_snapshot_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  write_atomic(path, [&](std::ostream& o) {
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "<Collection>\n";
    for (const PvdEntry& e : entries)
      o << fmt::format("<DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", e.time_s, e.file);
    o << "</Collection>\n</VTKFile>\n";
  });
}

double snapshot_vtp_time(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int k = 0; k < 3 && std::getline(in, line); ++k)
    if (const auto at = line.find("<!-- t_s = "); at != std::string::npos) return std::stod(line.substr(at + 11));
  throw std::runtime_error(path + ": not a hopper snapshot (no \"t_s = \" comment in its first lines)");
}

}  // namespace hopper

#include "interop/lammps_dump.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "core/input_error.hpp"

namespace hopper {
namespace {

struct LineReader {
  std::ifstream in;
  std::string file, line;
  std::size_t n = 0;
  bool next() {
    if (!std::getline(in, line)) return false;
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(fmt::format("{}:{}: {}", file, n, why)); }
  void expect_item(const std::string& item) {
    if (!next()) fail(fmt::format("truncated: expected \"ITEM: {}\"", item));
    if (line.rfind("ITEM: " + item, 0) != 0) fail(fmt::format("expected \"ITEM: {}\", found \"{}\"", item, line));
  }
};

std::vector<std::string> split(const std::string& s) {
  std::istringstream is(s);
  std::vector<std::string> w;
  for (std::string t; is >> t;) w.push_back(t);
  return w;
}

template <class T>
bool parse(const std::string& s, T& v) {
  if constexpr (std::is_floating_point_v<T>) {
    // strtod accepts what LAMMPS prints (1e-3, -0, inf/nan: refused below)
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && !s.empty();
  } else {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
  }
}

}  // namespace

LammpsDumpFrame read_lammps_dump(const std::string& path) {
  LineReader r;
  r.file = path;
  r.in.open(path);
  if (!r.in) throw InputError(path + ": cannot open the LAMMPS dump");
  LammpsDumpFrame f;
  f.file = path;
  r.expect_item("TIMESTEP");
  if (!r.next() || !parse(r.line, f.step) || f.step < 0) r.fail("expected the step number (an integer >= 0)");
  if (!r.next()) r.fail("truncated: expected \"ITEM: NUMBER OF ATOMS\"");
  if (r.line.rfind("ITEM: TIME", 0) == 0 && r.line.rfind("ITEM: TIMESTEP", 0) != 0) {
    double t = 0;
    if (!r.next() || !parse(r.line, t) || !std::isfinite(t)) r.fail("expected the time (a finite number)");
    f.time_s = t;
    if (!r.next()) r.fail("truncated: expected \"ITEM: NUMBER OF ATOMS\"");
  }
  if (r.line.rfind("ITEM: NUMBER OF ATOMS", 0) != 0)
    r.fail(fmt::format("expected \"ITEM: NUMBER OF ATOMS\", found \"{}\"", r.line));
  std::int64_t n = 0;
  if (!r.next() || !parse(r.line, n) || n < 0) r.fail("expected the number of atoms (an integer >= 0)");
  r.expect_item("BOX BOUNDS");
  for (int k = 0; k < 3; ++k)
    if (!r.next()) r.fail("truncated: expected three box-bound lines");
  r.expect_item("ATOMS");
  const auto cols = split(r.line.substr(std::string("ITEM: ATOMS").size()));
  std::map<std::string, std::size_t> at;
  for (std::size_t k = 0; k < cols.size(); ++k) at[cols[k]] = k;
  for (const char* c : {"id", "type", "x", "y", "vx", "vy", "radius"})
    if (!at.count(c))
      r.fail(fmt::format("column \"{}\" missing (needed: id type x y vx vy radius; optional: omegaz fx fy)", c));
  const bool has_w = at.count("omegaz"), has_f = at.count("fx") && at.count("fy");
  const std::size_t nn = std::size_t(n);
  f.id.resize(nn), f.type.resize(nn);
  for (auto* v : {&f.x, &f.y, &f.vx, &f.vy, &f.radius}) v->resize(nn);
  if (has_w) f.omegaz.resize(nn);
  if (has_f) f.fx.resize(nn), f.fy.resize(nn);
  struct Real {
    const char* name;
    std::vector<double>* v;
  };
  std::vector<Real> reals = {{"x", &f.x}, {"y", &f.y}, {"vx", &f.vx}, {"vy", &f.vy}, {"radius", &f.radius}};
  if (has_w) reals.push_back({"omegaz", &f.omegaz});
  if (has_f) reals.push_back({"fx", &f.fx}), reals.push_back({"fy", &f.fy});
  for (std::size_t k = 0; k < nn; ++k) {
    if (!r.next()) r.fail(fmt::format("truncated: {} of {} atom lines", k, nn));
    const auto w = split(r.line);
    if (w.size() != cols.size()) r.fail(fmt::format("{} values, the ATOMS line names {} columns", w.size(), cols.size()));
    if (!parse(w[at["id"]], f.id[k]) || f.id[k] < 1) r.fail(fmt::format("id \"{}\" is not a positive integer", w[at["id"]]));
    if (!parse(w[at["type"]], f.type[k]) || f.type[k] < 1)
      r.fail(fmt::format("type \"{}\" is not a positive integer", w[at["type"]]));
    for (const auto& c : reals) {
      const std::string& s = w[at[c.name]];
      double& v = (*c.v)[k];
      if (!parse(s, v) || !std::isfinite(v)) r.fail(fmt::format("{} = \"{}\" is not a finite number", c.name, s));
    }
    if (!(f.radius[k] > 0)) r.fail(fmt::format("radius {:g} is not positive", f.radius[k]));
  }
  while (r.next())
    if (!split(r.line).empty()) r.fail("more lines than NUMBER OF ATOMS says (one frame per file)");
  return f;
}

std::vector<std::string> list_lammps_dumps(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a folder of LAMMPS dumps");
  static const std::regex num("([0-9]+)[^0-9]*$");
  std::vector<std::pair<std::int64_t, std::string>> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    std::smatch m;
    if (name.rfind("log", 0) == 0 || !std::regex_search(name, m, num)) continue;
    files.emplace_back(std::stoll(m[1].str()), e.path().string());
  }
  if (files.empty()) throw InputError(dir + ": no dump files (expected dump.STEP.txt)");
  std::sort(files.begin(), files.end());
  std::vector<std::string> out;
  for (auto& f : files) out.push_back(std::move(f.second));
  return out;
}

LammpsLogInfo read_lammps_log(const std::string& path) {
  LammpsLogInfo info;
  std::ifstream in(path);
  static const std::regex ver(R"(^LAMMPS \((.*)\)\s*$)");
  static const std::regex loop(R"(^Loop time of ([0-9.eE+-]+) on [0-9]+ procs for ([0-9]+) steps)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (info.version.empty() && std::regex_match(line, m, ver)) info.version = m[1].str();
    if (std::regex_search(line, m, loop)) info.loop_s += std::stod(m[1].str()), info.loop_steps += std::stoll(m[2].str());
  }
  return info;
}

}  // namespace hopper

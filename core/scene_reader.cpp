#include "scene_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "scene_diff.hpp"
#include "scene_params.hpp"

namespace hopper {
namespace {

[[noreturn]] void fail(const std::string& file, std::string_view key, const std::string& what) {
  throw SceneError(fmt::format("{}: {}: {}", file, key, what));
}

std::string range_text(const ParamSpec& p) {
  if (p.kind == ParamKind::choice) return fmt::format("one of {}", p.choices);
  if (p.kind == ParamKind::boolean) return "true or false";
  if (p.kind == ParamKind::integer) return fmt::format("allowed range [{:.0f}, {:.0f}]", p.lo, p.hi);
  return fmt::format("allowed range [{:g}, {:g}]", p.lo, p.hi);
}

double checked_number(const toml::node& n, const std::string& file, const std::string& key) {
  if (auto v = n.value_exact<double>()) return *v;
  if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
  fail(file, key, "expected a number");
}

void apply_value(Scene& s, const ParamSpec& p, const toml::node& n, const std::string& file) {
  const std::string key = fmt::format("{}.{}", p.section, p.key);
  double v = 0;
  switch (p.kind) {
    case ParamKind::boolean:
      if (!n.is_boolean()) fail(file, key, "expected true or false");
      v = n.value<bool>().value() ? 1 : 0;
      break;
    case ParamKind::choice: {
      if (!n.is_string()) fail(file, key, fmt::format("expected a string, {}", range_text(p)));
      const std::string str = n.value<std::string>().value();
      const int found = choice_index(p, str);
      if (found < 0) fail(file, key, fmt::format("'{}' is not {}", str, range_text(p)));
      v = found;
      break;
    }
    case ParamKind::integer:
      if (!n.is_integer())  // counts: 2.5 blocks or grains mean nothing
        fail(file, key, n.is_number() ? fmt::format("{:g} must be an integer", checked_number(n, file, key))
                                      : std::string("must be an integer"));
      v = static_cast<double>(n.value<int64_t>().value());
      break;
    case ParamKind::real: v = checked_number(n, file, key); break;
  }
  if (!std::isfinite(v) || v < p.lo || v > p.hi)
    fail(file, key, fmt::format("{:g} is out of range: {}", v, range_text(p)));
  set_param(p, s, v);
}

double req_number(const toml::table& t, const char* k, const std::string& file, const std::string& where,
                  double dflt = NAN) {
  const toml::node* n = t.get(k);
  if (!n) {
    if (!std::isnan(dflt)) return dflt;
    fail(file, fmt::format("{}.{}", where, k), "missing");
  }
  double v = checked_number(*n, file, fmt::format("{}.{}", where, k));
  if (!std::isfinite(v)) fail(file, fmt::format("{}.{}", where, k), "must be finite");
  return v;
}

void check_keys(const toml::table& t, std::initializer_list<std::string_view> allowed, const std::string& file,
                const std::string& where) {
  for (auto&& [k, v] : t) {
    bool ok = false;
    for (auto a : allowed) ok = ok || a == k.str();
    if (!ok) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(file, fmt::format("{}.{}", where, k.str()), fmt::format("unknown key (allowed: {})", list));
    }
  }
}

GrainInit grain_from_table(const toml::table& t, const std::string& file, const std::string& where) {
  check_keys(t, {"x_mm", "y_mm", "vx_m_s", "vy_m_s", "omega_rad_s", "diameter_mm"}, file, where);
  GrainInit g{req_number(t, "x_mm", file, where) * 1e-3, req_number(t, "y_mm", file, where) * 1e-3,
              req_number(t, "vx_m_s", file, where, 0), req_number(t, "vy_m_s", file, where, 0),
              req_number(t, "omega_rad_s", file, where, 0), req_number(t, "diameter_mm", file, where) * 1e-3};
  if (g.diameter_m <= 0) fail(file, where + ".diameter_mm", "must be > 0");
  return g;
}

// The whole of a file, or why it cannot be read. `noun` names what the file should
// be ("scene file"), for "is a directory, not a scene file".
struct FileText {
  std::string text, error;
  bool missing = false;
};

FileText slurp(const std::filesystem::path& path, std::string_view noun) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (st.type() == std::filesystem::file_type::not_found) return {"", "no such file", true};
  if (st.type() == std::filesystem::file_type::directory)
    return {"", fmt::format("is a directory, not a {}", noun)};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {"", fmt::format("cannot open: {}", std::strerror(errno))};
  FileText out;
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.text.append(buf, n);
  if (std::ferror(f)) out.error = fmt::format("cannot read: {}", std::strerror(errno));
  std::fclose(f);
  return out;
}

toml::table parse_toml(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw SceneError(fmt::format("{}:{}:{}: TOML parse error: {}", name, e.source().begin.line,
                                 e.source().begin.column, std::string(e.description())));
  }
}

// std::from_chars, not strtod: it rejects leading blanks, hex and locale forms, and
// reports where the number stopped, so "2abc" is an error rather than 2.
std::optional<double> parse_double(std::string_view field) {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (field.empty() || end != field.data() + field.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return INFINITY;  // 1e999: as non-finite as inf
  if (ec != std::errc()) return std::nullopt;
  return v;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Strict: exactly the header, exactly 6 finite numbers a row, no empty row between rows
// (trailing empty lines are fine). A lenient reader would turn a typo into a grain.
std::vector<GrainInit> read_grains_csv(const std::string& path, const std::string& file) {
  const auto where = [&](int line, const std::string& what) {
    return SceneError(fmt::format("{}:{}: {} (scene.grains_csv of {})", path, line, what, file));
  };
  const FileText ft = slurp(path, "CSV file");
  if (!ft.error.empty()) throw SceneError(fmt::format("{}: {} (scene.grains_csv of {})", path, ft.error, file));
  constexpr std::array<std::string_view, 6> kColumns = {"x_mm", "y_mm", "vx_m_s", "vy_m_s", "omega_rad_s",
                                                        "diameter_mm"};
  const std::string header = "x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm";
  std::istringstream in(ft.text);
  std::string line;
  std::getline(in, line);
  if (trim(line) != header) throw where(1, fmt::format("the header must be '{}', found '{}'", header, trim(line)));
  std::vector<GrainInit> out;
  int row = 1, empty_row = 0;
  while (std::getline(in, line)) {
    ++row;
    if (trim(line).empty()) {
      if (!empty_row) empty_row = row;
      continue;
    }
    if (empty_row) throw where(empty_row, "empty row");
    std::vector<std::string_view> fields;
    std::string_view rest = line;
    for (auto comma = rest.find(','); ; comma = rest.find(',')) {
      fields.push_back(trim(rest.substr(0, comma)));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    if (fields.size() != kColumns.size())
      throw where(row, fmt::format("expected {} columns ({}), found {}", kColumns.size(), header, fields.size()));
    double v[6];
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const auto x = parse_double(fields[c]);
      if (!x) throw where(row, fmt::format("column {}: '{}' is not a number", kColumns[c], fields[c]));
      if (!std::isfinite(*x)) throw where(row, fmt::format("column {}: '{}' is not a finite number", kColumns[c], fields[c]));
      v[c] = *x;
    }
    if (v[5] <= 0) throw where(row, fmt::format("column diameter_mm: {:g} must be > 0", v[5]));
    out.push_back({v[0] * 1e-3, v[1] * 1e-3, v[2], v[3], v[4], v[5] * 1e-3});
  }
  return out;
}

// `chain` holds the files being applied, outermost first: display names and the
// canonical paths that detect a cycle however a file is spelled ("./a.toml", "a.toml").
struct ExtendsChain {
  std::vector<std::string> names, keys;
};

std::string file_key(const std::filesystem::path& p) {
  std::error_code ec;
  auto k = std::filesystem::weakly_canonical(p, ec);
  return ec ? std::filesystem::absolute(p).lexically_normal().string() : k.string();
}

// [reduction]: the scene reduces another file (`of`) by a measured bias; `of` is read and
// compared once the whole file is applied (scene_from_table).
void read_reduction(Scene& s, const toml::node& node, const std::string& file, const std::filesystem::path& dir) {
  const toml::table* t = node.as_table();
  if (!t) fail(file, "reduction", "expected a table: [reduction]");
  check_keys(*t, {"of", "quantity", "bias_pct", "measured", "source"}, file, "reduction");
  const auto text = [&](const char* k, bool required) {
    const toml::node* n = t->get(k);
    if (!n) {
      if (required) fail(file, fmt::format("reduction.{}", k), "missing");
      return std::string();
    }
    if (!n->is_string() || n->value<std::string>()->empty())
      fail(file, fmt::format("reduction.{}", k), "expected a non-empty string");
    return n->value<std::string>().value();
  };
  Scene::Reduction r{};
  r.of = (dir / text("of", true)).lexically_normal().string();
  r.source = text("source", true);
  r.measured = text("measured", false);
  const ParamSpec& q = *find_param("run", "target_quantity");
  r.quantity = TargetQuantity::outlet_flow_rate;
  if (const std::string name = text("quantity", false); !name.empty()) {
    const int i = choice_index(q, name);
    if (i < 0) fail(file, "reduction.quantity", fmt::format("'{}' is not {}", name, range_text(q)));
    r.quantity = static_cast<TargetQuantity>(i);
  }
  // The measured range of the bias, in % of the full setting's value: [lo, hi], or one number.
  const toml::node* b = t->get("bias_pct");
  if (!b) fail(file, "reduction.bias_pct", "missing (the measured bias in %: [lo, hi] or one number)");
  std::vector<double> v;
  if (const toml::array* a = b->as_array())
    for (const auto& e : *a) v.push_back(checked_number(e, file, "reduction.bias_pct"));
  else
    v.push_back(checked_number(*b, file, "reduction.bias_pct"));
  if (v.empty() || v.size() > 2) fail(file, "reduction.bias_pct", "expected one number or two: [lo, hi]");
  for (double x : v)
    if (!std::isfinite(x) || x <= -100 || x > 1000)
      fail(file, "reduction.bias_pct", fmt::format("{:g} is out of range: allowed (-100, 1000] %", x));
  r.bias_lo_pct = std::min(v.front(), v.back()), r.bias_hi_pct = std::max(v.front(), v.back());
  s.reduction = r;
}

void apply_table(Scene& s, const toml::table& root, const std::string& file, const std::filesystem::path& dir,
                 ExtendsChain& chain) {
  if (auto ext = root.get("extends")) {
    if (!ext->is_string()) fail(file, "extends", "expected a file name");
    const std::string target = ext->value<std::string>().value();
    const auto base = (dir / target).lexically_normal();
    const std::string said = fmt::format("extends = \"{}\"", target);
    const std::string key = file_key(base);
    for (std::size_t i = 0; i < chain.keys.size(); ++i)
      if (chain.keys[i] == key) {
        std::string loop;
        for (std::size_t j = i; j < chain.names.size(); ++j) loop += chain.names[j] + " -> ";
        fail(file, said, fmt::format("circular ({}{})", loop, base.string()));
      }
    const FileText ft = slurp(base, "scene file");
    if (!ft.error.empty())
      fail(file, said, fmt::format("{} (resolved to {})", ft.missing ? "file not found" : ft.error,
                                   std::filesystem::absolute(base).lexically_normal().string()));
    const toml::table bt = parse_toml(ft.text, base.string());
    chain.names.push_back(base.string()), chain.keys.push_back(key);
    apply_table(s, bt, base.string(), base.parent_path(), chain);
    chain.names.pop_back(), chain.keys.pop_back();
  }
  for (auto&& [sec, node] : root) {
    const std::string section(sec.str());
    if (section == "extends") continue;
    if (section == "reduction") {
      read_reduction(s, node, file, dir);
      continue;
    }
    if (section == "wall" || section == "grain") {
      auto* arr = node.as_array();
      if (!arr) fail(file, section, "expected an array of tables: [[" + section + "]]");
      int idx = 0;
      for (auto& el : *arr) {
        const std::string where = fmt::format("{}[{}]", section, idx++);
        auto* t = el.as_table();
        if (!t) fail(file, where, "expected a table");
        if (section == "wall") {
          check_keys(*t, {"x0_mm", "y0_mm", "x1_mm", "y1_mm"}, file, where);
          Segment w{req_number(*t, "x0_mm", file, where) * 1e-3, req_number(*t, "y0_mm", file, where) * 1e-3,
                    req_number(*t, "x1_mm", file, where) * 1e-3, req_number(*t, "y1_mm", file, where) * 1e-3};
          if (std::hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m) <= 0) fail(file, where, "wall has zero length");
          s.walls.push_back(w);
        } else {
          s.grains_init.push_back(grain_from_table(*t, file, where));
        }
      }
      continue;
    }
    auto* tbl = node.as_table();
    if (!tbl) fail(file, section, "unknown top-level key (expected a table such as [hopper])");
    for (auto&& [k, v] : *tbl) {
      const std::string key(k.str());
      if (section == "scene" && key == "grains_csv") {
        if (!v.is_string()) fail(file, "scene.grains_csv", "expected a file name");
        s.grains_csv = v.value<std::string>().value();
        auto csv = s.grains_csv;
        if (!std::filesystem::path(csv).is_absolute()) csv = (dir / csv).string();
        auto g = read_grains_csv(csv, file);
        s.grains_init.insert(s.grains_init.end(), g.begin(), g.end());
        continue;
      }
      const ParamSpec* p = find_param(section, key);
      if (!p) {
        std::string list;
        for (const auto& q : scene_params())
          if (q.section == section) list += (list.empty() ? "" : ", ") + std::string(q.key);
        if (list.empty()) fail(file, section, "unknown table");
        fail(file, section + "." + key, fmt::format("unknown key (allowed in [{}]: {})", section, list));
      }
      apply_value(s, *p, v, file);
    }
  }
}

void apply_override(Scene& s, const std::string& ov) {
  auto eq = ov.find('=');
  auto dot = ov.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    fail("--set", ov, "expected section.key=value");
  const std::string sec = ov.substr(0, dot), key = ov.substr(dot + 1, eq - dot - 1);
  const ParamSpec* p = find_param(sec, key);
  if (!p) fail("--set", sec + "." + key, "unknown key");
  toml::table t;
  try {
    t = toml::parse("v = " + ov.substr(eq + 1));
  } catch (const toml::parse_error&) {
    try {  // bare words are strings: --set contact.tangential_stiffness=paper
      t = toml::parse("v = \"" + ov.substr(eq + 1) + "\"");
    } catch (const toml::parse_error&) {
      fail("--set", sec + "." + key, "cannot parse the value");
    }
  }
  apply_value(s, *p, *t.get("v"), "--set");
}

Scene read_scene_file(const std::string& path, const std::vector<std::string>& overrides, bool reduction_base);

// A reduction's full setting, read as a scene of its own; what the reduced file (before
// any --set) changes against it.
void resolve_reduction(Scene& s) {
  Scene::Reduction& r = *s.reduction;
  const std::string said = fmt::format("reduction.of = \"{}\"", r.of);
  if (file_key(r.of) == file_key(s.source)) fail(s.source, said, "a scene cannot be a reduction of itself");
  const Scene full = [&] {
    try {
      return read_scene_file(r.of, {}, true);
    } catch (const SceneError& e) {
      fail(s.source, said, e.what());
    }
  }();
  const auto d = scene_differences(full, s);
  if (d.empty()) fail(s.source, said, "reduces nothing: every parameter equals the full setting's");
  for (const auto& x : d) r.changed_keys.push_back(x.key), r.changes.push_back(changes_text({x}));
}

Scene scene_from_table(const toml::table& root, const std::string& name, const std::vector<std::string>& overrides,
                       bool reduction_base = false) {
  Scene s = default_scene();
  s.source = name;
  ExtendsChain chain{{name}, {file_key(name)}};
  apply_table(s, root, name, std::filesystem::path(name).parent_path(), chain);
  if (s.reduction && reduction_base)  // the bias is measured against the full setting, not another reduction
    fail(name, "reduction", "the full setting of a reduction may not itself be a reduction");
  if (s.reduction) resolve_reduction(s);
  const Scene file_scene = s;
  for (const auto& ov : overrides) apply_override(s, ov);
  if (s.reduction && !overrides.empty()) {
    const auto& keys = s.reduction->changed_keys;
    for (const auto& d : scene_differences(file_scene, s))
      if (std::find(keys.begin(), keys.end(), d.key) != keys.end()) s.reduction->overridden.push_back(d.key);
  }
  validate_scene(s);
  return s;
}

// An empty file is a valid scene (the defaults table is the paper scene), but a user who
// meant to write one should hear that nothing was set. Once per file: a trade study
// reads its scene once per row.
void note_sets_nothing(const std::string& path) {
  static std::mutex m;
  static std::set<std::string> noted;
  const std::lock_guard lock(m);
  if (noted.insert(path).second)
    fmt::print(stderr, "note: {} sets no parameters: running the defaults (the paper scene)\n", path);
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
  return scene_from_table(parse_toml(text, name), name, overrides);
}

namespace {
Scene read_scene_file(const std::string& path, const std::vector<std::string>& overrides, bool reduction_base) {
  const FileText ft = slurp(path, "scene file");
  if (!ft.error.empty()) throw SceneError(fmt::format("{}: {}", path, ft.error));
  const toml::table root = parse_toml(ft.text, path);
  Scene s = scene_from_table(root, path, overrides, reduction_base);
  if (root.empty()) note_sets_nothing(path);
  return s;
}
}  // namespace

Scene read_scene(const std::string& path, const std::vector<std::string>& overrides) {
  return read_scene_file(path, overrides, false);
}

void validate_scene(const Scene& s) {
  const std::string& f = s.source;
  const auto& h = s.hopper;
  const double dmax = s.max_diameter();
  if (s.fill.friction < 0 && s.fill.friction != -1)
    fail(f, "fill.friction", fmt::format("{:g} must be -1 (material.friction, material.wall_friction) or in [0, 2]",
                                         s.fill.friction));
  if (s.fill.restitution < 0 && s.fill.restitution != -1)
    fail(f, "fill.restitution", fmt::format("{:g} must be -1 (material.restitution) or in [0, 1]",
                                            s.fill.restitution));
  if (s.plate.spin_friction < 0 && s.plate.spin_friction != -1)
    fail(f, "plate.spin_friction", fmt::format("{:g} must be -1 (plate.friction) or in [0, 2]", s.plate.spin_friction));
  if (s.kind == SceneKind::hopper) {
    // g* = g sin(tilt) drives the pour, the settle test (units of m_S g* d_S) and the flow:
    // at g* = 0 nothing falls, the pile never settles and every measurement is void.
    if (!(s.gravity.effective() > 0)) {
      const bool tilt = !(s.gravity.tilt_deg > 0);
      fail(f, tilt ? "gravity.tilt_deg" : "gravity.g_m_s2",
           fmt::format("{:g} must be > 0 in a hopper scene: g* = g sin(tilt) = 0, nothing can be poured",
                       tilt ? s.gravity.tilt_deg : s.gravity.g_m_s2));
    }
    if (h.outlet_m >= h.width_m)
      fail(f, "hopper.outlet_mm", fmt::format("{:g} must be smaller than hopper.width_mm = {:g}", h.outlet_m * 1e3,
                                              h.width_m * 1e3));
    if (h.baffle_height_m >= h.height_m)
      fail(f, "hopper.baffle_height_mm", fmt::format("{:g} must be below hopper.height_mm = {:g}",
                                                     h.baffle_height_m * 1e3, h.height_m * 1e3));
    if (h.width_m < 4 * dmax)
      fail(f, "hopper.width_mm", fmt::format("{:g} must hold at least 4 of the largest grains ({:g} mm)",
                                             h.width_m * 1e3, 4 * dmax * 1e3));
    if (s.fill.grain_count == 0) {
      const double top = h.height_m - 3 * dmax;  // room for recycled grains to enter above the pile
      if (s.fill.fill_height_m <= h.baffle_height_m + dmax || s.fill.fill_height_m > top)
        fail(f, "fill.fill_height_mm", fmt::format("{:g} must lie in ({:g}, {:g}]: above the baffles and 3 grain "
                                                   "diameters below the wall top",
                                                   s.fill.fill_height_m * 1e3, (h.baffle_height_m + dmax) * 1e3,
                                                   top * 1e3));
    }
    if (s.fill.drop_height_m > 0 && !(s.fill.rain_band_m > 0))
      fail(f, "fill.drop_height_mm", fmt::format("{:g} applies to the rain only: set fill.rain_band_mm > 0 (the batches "
                                                 "start just above the pile)", s.fill.drop_height_m * 1e3));
    if (s.fill.rain_band_m > 0 && (s.fill.rain_band_m < 2 * dmax || s.fill.rain_band_m > h.height_m - h.baffle_height_m))
      fail(f, "fill.rain_band_mm", fmt::format("{:g} must lie in [{:g}, {:g}]: at least one largest grain across and "
                                               "within the hopper above the baffles", s.fill.rain_band_m * 1e3,
                                               2 * dmax * 1e3, (h.height_m - h.baffle_height_m) * 1e3));
    if (!s.grains_init.empty())
      fail(f, "grain", "explicit grains belong to scene.kind = \"free\"; a hopper scene pours its own");
    // A grain falling from Hb to 0 must be seen below Hb by at least one sample, or the
    // outlet counter would miss it (measure/outlet_flow.hpp).
    const double fall = std::sqrt(2 * h.baffle_height_m / std::max(s.gravity.effective(), 1e-300));
    if (s.run.sample_interval_s > 0.5 * fall)
      fail(f, "run.sample_interval_s",
           fmt::format("{:g} s must be below half the free-fall time from the baffles to the bottom ({:g} s)",
                       s.run.sample_interval_s, 0.5 * fall));
    if (s.recycle.check_interval_s > s.run.sample_interval_s)
      fail(f, "recycle.check_interval_s", fmt::format("{:g} s must not exceed run.sample_interval_s = {:g} s",
                                                      s.recycle.check_interval_s, s.run.sample_interval_s));
    // [measure]: the field grid must stay a small part of memory and of a sample's cost.
    const double cells = std::ceil(h.width_m / s.measure.field_cell_m) * std::ceil(h.height_m / s.measure.field_cell_m);
    if (s.measure.fields && cells > 4e6)
      fail(f, "measure.field_cell_mm", fmt::format("{:g} mm makes {:.3g} grid cells over the hopper (at most 4e6)",
                                                   s.measure.field_cell_m * 1e3, cells));
    if (s.measure.columns && s.measure.column_cell_m > s.measure.column_height_m)
      fail(f, "measure.column_cell_mm", fmt::format("{:g} must not exceed measure.column_height_mm = {:g}",
                                                    s.measure.column_cell_m * 1e3, s.measure.column_height_m * 1e3));
  } else {
    if (s.grains_init.empty()) fail(f, "grain", "a free scene needs at least one [[grain]] or scene.grains_csv");
    const auto& d = s.domain;
    const bool derived = d.xmin_m == 0 && d.xmax_m == 0 && d.ymin_m == 0 && d.ymax_m == 0;
    if (!derived && (d.xmax_m <= d.xmin_m || d.ymax_m <= d.ymin_m))
      fail(f, "domain", "xmax_mm must exceed xmin_mm and ymax_mm must exceed ymin_mm");
    for (size_t i = 0; i < s.grains_init.size(); ++i) {
      const auto& g = s.grains_init[i];
      if (!derived && (g.x_m < d.xmin_m || g.x_m > d.xmax_m || g.y_m < d.ymin_m || g.y_m > d.ymax_m))
        fail(f, fmt::format("grain[{}]", i), "lies outside the [domain] box");
    }
    // Initial overlaps beyond the blow-up limit would explode at the first step.
    for (size_t i = 0; i < s.grains_init.size() && s.grains_init.size() <= 5000; ++i)
      for (size_t j = i + 1; j < s.grains_init.size(); ++j) {
        const auto &a = s.grains_init[i], &b = s.grains_init[j];
        const double ov = 0.5 * (a.diameter_m + b.diameter_m) - std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
        if (ov > s.safety.max_overlap_fraction * 0.5 * std::min(a.diameter_m, b.diameter_m))
          fail(f, fmt::format("grain[{}]", j), fmt::format("overlaps grain[{}] by {:g} mm", i, ov * 1e3));
      }
  }
  if (s.output.snapshot_interval_s > 0 && s.output.snapshot_interval_s < s.time.dt_s)
    fail(f, "output.snapshot_interval_s", "must be 0 (none) or at least one time step");
  if (s.output.dense_snapshot_to_s > 0 && s.output.dense_snapshot_to_s <= s.output.dense_snapshot_from_s)
    fail(f, "output.dense_snapshot_to_s", "must be after output.dense_snapshot_from_s (or both 0: no window)");
  if (s.run.sample_interval_s < s.time.dt_s)
    fail(f, "run.sample_interval_s", fmt::format("must be at least time.dt_s = {:g}", s.time.dt_s));
}

namespace {
// The shortest decimal of `si` in a unit of `to_si` SI units that reads back (x to_si, as
// the reader converts) to exactly `si`: the canonical text is then a fixed point
// (write -> read -> write gives the same text and the same hash), and 2 mm prints as 2,
// not as 2.0000000000000004.
std::string in_unit(double si, double to_si) {
  for (int digits = 1; digits <= 17; ++digits) {
    const double v = std::strtod(fmt::format("{:.{}g}", si / to_si, digits).c_str(), nullptr);
    if (v * to_si == si) return fmt::format("{}", v);  // shortest text of v: "100", not "1e+02"
  }
  return fmt::format("{:.17g}", si / to_si);
}
}  // namespace

std::string canonical_toml(const Scene& s) {
  std::string out;
  std::string_view section;
  for (const auto& p : scene_params()) {
    const double v = param_value(p, s);
    if (!p.written_at_default && v == p.def) continue;
    if (p.section != section) {  // a section's header only with a key written (all at default: no header)
      section = p.section;
      out += fmt::format("{}[{}]\n", out.empty() ? "" : "\n", section);
    }
    switch (p.kind) {
      case ParamKind::boolean: out += fmt::format("{} = {}\n", p.key, v != 0 ? "true" : "false"); break;
      case ParamKind::integer: out += fmt::format("{} = {}\n", p.key, static_cast<int64_t>(v)); break;
      case ParamKind::choice: out += fmt::format("{} = \"{}\"\n", p.key, choice_name(p, static_cast<int>(v))); break;
      case ParamKind::real: out += fmt::format("{} = {}\n", p.key, in_unit(*p.real(const_cast<Scene&>(s)), p.to_si)); break;
    }
  }
  for (const auto& w : s.walls)
    out += fmt::format("\n[[wall]]\nx0_mm = {}\ny0_mm = {}\nx1_mm = {}\ny1_mm = {}\n", in_unit(w.x0_m, 1e-3),
                       in_unit(w.y0_m, 1e-3), in_unit(w.x1_m, 1e-3), in_unit(w.y1_m, 1e-3));
  for (const auto& g : s.grains_init)
    out += fmt::format(
        "\n[[grain]]\nx_mm = {}\ny_mm = {}\nvx_m_s = {}\nvy_m_s = {}\nomega_rad_s = {}\ndiameter_mm = {}\n",
        in_unit(g.x_m, 1e-3), in_unit(g.y_m, 1e-3), in_unit(g.vx_m_s, 1), in_unit(g.vy_m_s, 1), in_unit(g.omega_rad_s, 1),
        in_unit(g.diameter_m, 1e-3));
  return out;
}

}  // namespace hopper

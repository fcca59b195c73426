#include "compare/metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "compare/provenance_diff.hpp"
#include "compare/stats.hpp"
#include "measure/stats.hpp"
#include "compare/sweep_tables.hpp"
#include "core/input_error.hpp"
#include "io/results_json.hpp"

namespace hopper {
namespace {

double combined_error(double ea, double eb) {
  const double va = std::isfinite(ea) ? ea * ea : 0, vb = std::isfinite(eb) ? eb * eb : 0;
  return std::sqrt(va + vb);
}

// Block averages of `blocks` blocks have blocks - 1 degrees of freedom; fewer than 2
// blocks (or an unknown count, version 1 files) fall back to the normal limit.
double block_dof(int blocks) { return blocks >= 2 ? blocks - 1.0 : unknown_dof; }

// A number against NaN is a mismatch (it fails unless ignored); NaN on both sides only
// means neither run measured it (a clogged run has no flow rate).
bool finite_pair(double a, double b, Metric& m) {
  const bool fa = std::isfinite(a), fb = std::isfinite(b);
  if (fa && fb) return true;
  if (!fa && !fb) {
    m.not_compared = "NaN in both";
  } else {
    m.not_compared = fmt::format("NaN in {} only", fa ? "B" : "A");
    m.mismatch = true;
  }
  return false;
}

void add_provenance(const Results& a, const Results& b, const std::string& row, Comparison& out) {
  auto line = [&](const std::string& what, const std::string& va, const std::string& vb) {
    out.provenance.push_back({row, what, va, vb, va == vb});
  };
  line("engine", a.engine, b.engine);
  line("version", a.version + " (" + a.git + ")", b.version + " (" + b.git + ")");
  if (!a.build.empty() || !b.build.empty()) line("build", a.build, b.build);
  line("scene sha256", a.scene.sha256, b.scene.sha256);
  line("fill hash", a.scene.fill_hash, b.scene.fill_hash);
  line("seed", std::to_string(a.seed), std::to_string(b.seed));
  line("threads", threads_text(a), threads_text(b));
  line("grains", std::to_string(a.grains), std::to_string(b.grains));
  line("schema version", std::to_string(a.schema_version), std::to_string(b.schema_version));
  line("measured simulated time (s)", fmt::format("{:.6g}", a.timing.measured_sim_s),
       fmt::format("{:.6g}", b.timing.measured_sim_s));
  line("wall time (s)", fmt::format("{:.4g}", a.timing.wall_s), fmt::format("{:.4g}", b.timing.wall_s));
  for (const auto& d : provenance_differences(a, b)) out.differences.push_back(row.empty() ? d : row + ": " + d);
}

// The sizes list of a clogging measurement, when it has one (expected shape, issue 11:
// "clogging": {"extra": {"avalanche_sizes": [integers >= 0], "arches": [...]}}).
std::vector<double> avalanche_sizes(const Measurement& m, const std::string& where) {
  if (!m.extra.contains("avalanche_sizes")) return {};
  const auto& s = m.extra["avalanche_sizes"];
  if (!s.is_array())
    throw InputError(fmt::format("{}: clogging.extra.avalanche_sizes must be a list of integers", where));
  std::vector<double> v;
  for (const auto& x : s) {
    if (!x.is_number_integer() || x.get<std::int64_t>() < 0)
      throw InputError(fmt::format("{}: clogging.extra.avalanche_sizes holds {} (allowed: integers >= 0)", where,
                                   x.dump()));
    v.push_back(static_cast<double>(x.get<std::int64_t>()));
  }
  return v;
}

// Arches (clogs) per second of measured simulated time, compared as Poisson rates.
void compare_arch_rates(const RunData& a, const RunData& b, const std::string& row, Comparison& out) {
  const auto& ma = a.results.measurements.at("clogging").extra;
  const auto& mb = b.results.measurements.at("clogging").extra;
  if (!ma.contains("arches") || !mb.contains("arches") || !ma["arches"].is_array() || !mb["arches"].is_array())
    return;
  Metric m;
  m.row = row, m.name = "clogging.arch_rate", m.kind = MetricKind::rate, m.unit = "1/s";
  const double ta = a.results.timing.measured_sim_s, tb = b.results.timing.measured_sim_s;
  if (!(ta > 0) || !(tb > 0)) {
    m.not_compared = "no measured simulated time";
  } else {
    const auto ka = static_cast<std::int64_t>(ma["arches"].size()), kb = static_cast<std::int64_t>(mb["arches"].size());
    const RateComparison rc = compare_poisson_rates(ka, ta, kb, tb);
    m.a = rc.rate_a, m.b = rc.rate_b, m.difference = m.a - m.b;
    m.err_a = std::sqrt(double(ka)) / ta, m.err_b = std::sqrt(double(kb)) / tb;
    m.difference_err = combined_error(m.err_a, m.err_b);
    m.relative = relative_difference(m.a, m.b);
    m.p_value = rc.p_value;
    m.test = fmt::format("Poisson rates: ratio {:.3g} [{:.3g}, {:.3g}], p = {:.3g}", rc.ratio.estimate,
                         rc.ratio.lower, rc.ratio.upper, rc.p_value);
  }
  out.metrics.push_back(m);
}

}  // namespace

const char* kind_name(MetricKind k) {
  switch (k) {
    case MetricKind::estimate: return "estimate";
    case MetricKind::value: return "value";
    case MetricKind::profile: return "profile";
    case MetricKind::field: return "field";
    case MetricKind::distribution: return "distribution";
    case MetricKind::rate: return "rate";
    case MetricKind::series: return "series";
    case MetricKind::derived: return "derived";
  }
  return "?";
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::pass: return "PASS";
    case Verdict::fail: return "FAIL";
    case Verdict::info: return "info";
  }
  return "?";
}

double relative_difference(double a, double b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale == 0 ? 0.0 : std::abs(a - b) / scale;
}

Metric compare_estimate(const std::string& name, const Estimate& a, const Estimate& b) {
  Metric m;
  m.name = name, m.kind = MetricKind::estimate, m.unit = a.unit.empty() ? b.unit : a.unit;
  m.a = a.mean, m.b = b.mean, m.err_a = a.stderr_, m.err_b = b.stderr_;
  if (!finite_pair(a.mean, b.mean, m)) return m;
  m.difference = a.mean - b.mean;
  m.relative = relative_difference(a.mean, b.mean);
  m.difference_err = combined_error(a.stderr_, b.stderr_);
  const bool errors_ok = a.stderr_ >= 0 && b.stderr_ >= 0 && m.difference_err > 0;
  if (!errors_ok) {
    // No error bar on either side (or an invalid one): equal means are still equal, and
    // different ones are infinitely many sigmas apart.
    m.z = m.difference == 0 ? 0.0 : INFINITY;
    m.p_value = m.difference == 0 ? 1.0 : 0.0;
    m.test = fmt::format("no error bars (stderr {} and {}): z {}", a.stderr_, b.stderr_, m.z);
    return m;
  }
  const WelchTest w = welch_test(a.mean, a.stderr_, block_dof(a.blocks), b.mean, b.stderr_, block_dof(b.blocks));
  m.z = w.z, m.p_value = w.p_value;
  m.test = fmt::format("Welch: z = {:.3g}, t = {:.3g} ({} dof), p = {:.3g}", w.z, w.t,
                       std::isinf(w.dof) ? std::string("inf") : fmt::format("{:.1f}", w.dof), w.p_value);
  return m;
}

std::string value_role(const std::string& name) {
  // Inputs of the protocol and counts of its bookkeeping: what the run was asked to do
  // (target_avalanches, interval_s = clog.interval_tau in seconds, the adaptive stop's
  // target) or how it got there (retries, where the tail fit started, how many it used).
  static const std::set<std::string> settings = {
      "clogging.target_avalanches", "clogging.interval_s",     "clogging.unclog_retries", "clogging.tail_start",
      "clogging.tail_count",        "adaptive.target_rel_error", "adaptive.transient_used_s", "adaptive.measured_s",
      "adaptive.target_reached",    "adaptive.rel_error_at_stop", "adaptive.transient_steady"};
  if (settings.contains(name)) return "setting";
  // The flow-rate estimate in other units and its total, without the error bar: judged
  // through outlet_flow.flow_rate's Welch test.
  if (name == "outlet_flow.flow_rate_kg_per_s" || name == "outlet_flow.mass_out_kg") return "derived";
  // Every other clogging value is a function of the avalanche sizes and the arches, which
  // clogging.avalanche_sizes (KS), .mean (Welch) and clogging.arch_rate (Poisson) test.
  if (name.starts_with("clogging.")) return "derived";
  return "";
}

Metric compare_value(const std::string& name, double a, double b) {
  Metric m;
  m.name = name, m.kind = MetricKind::value, m.a = a, m.b = b;
  const std::string role = value_role(name);
  m.setting = role == "setting";
  if (role == "derived") m.kind = MetricKind::derived;
  // A plain value's unit is in its key ("critical_height_mm", "flow_rate_kg_per_s").
  if (!finite_pair(a, b, m)) return m;
  m.difference = a - b;
  m.relative = relative_difference(a, b);
  m.test = fmt::format("relative difference {:.3g}", m.relative);
  return m;
}

Metric compare_series(const std::string& name, const std::vector<double>& t_a, const std::vector<double>& a,
                      const std::vector<double>& t_b, const std::vector<double>& b) {
  Metric m;
  m.name = name, m.kind = MetricKind::series;
  // The same sample times up to round-off (Box2D's scaled clock differs in the last digits).
  bool same_t = t_a.size() == t_b.size() && !t_a.empty();
  const double span = same_t ? std::abs(t_a.back() - t_a.front()) + 1e-300 : 0;
  for (std::size_t i = 0; same_t && i < t_a.size(); ++i) same_t = std::abs(t_a[i] - t_b[i]) <= 1e-9 * span;
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return v.empty() ? NAN : sum / double(v.size());
  };
  if (!same_t || a.size() != t_a.size() || b.size() != t_b.size() || a.empty()) {
    m.a = mean(a), m.b = mean(b);  // shown, not compared
    m.mismatch = !a.empty() && !b.empty();  // a set that judges series (identical.toml) fails it
    m.not_compared = t_a.empty() || t_b.empty()
                         ? fmt::format("no sample times ({} and {} samples)", a.size(), b.size())
                         : fmt::format("sample times differ ({} samples from {:.4g} s, {} from {:.4g} s)", t_a.size(),
                                       t_a.front(), t_b.size(), t_b.front());
    return m;
  }
  double sa = 0, sb = 0, scale = 0, worst = 0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sa += a[i], sb += b[i];
    scale = std::max({scale, std::abs(a[i]), std::abs(b[i])});
    if (std::abs(a[i] - b[i]) > worst) worst = std::abs(a[i] - b[i]), at = i;
  }
  m.a = sa / double(a.size()), m.b = sb / double(b.size());
  m.difference = m.a - m.b;
  m.max_abs = worst;
  m.relative = scale > 0 ? worst / scale : 0;
  m.test = worst == 0 ? fmt::format("{} samples identical", a.size())
                      : fmt::format("largest difference {:.3g} at t = {:.6g} s (of {} samples)", worst, t_a[at], a.size());
  return m;
}

Metric compare_profile(const std::string& name, const Profile& a, const Profile& b) {
  Metric m;
  m.name = name, m.kind = MetricKind::profile, m.unit = a.unit.empty() ? b.unit : a.unit;
  if (a.x != b.x || a.x.size() != a.mean.size() || b.x.size() != b.mean.size()) {
    m.not_compared = fmt::format("x grids differ ({} and {} points{})", a.x.size(), b.x.size(),
                                 a.x.size() == b.x.size() ? ", other positions" : "");
    return m;
  }
  auto err = [](const Profile& p) {
    return p.stderr_.size() == p.mean.size() ? p.stderr_ : std::vector<double>(p.mean.size(), NAN);
  };
  const std::vector<double> ea = err(a), eb = err(b);
  const ProfileComparison pc = compare_profiles(a.mean, ea, b.mean, eb);
  // The largest plain difference too: points with no error bar still count there, so
  // identical profiles read 0 and a moved point shows even without errors.
  double max_abs = 0;
  int worst_plain = -1, shared = 0;
  for (std::size_t i = 0; i < a.mean.size(); ++i) {
    if (!std::isfinite(a.mean[i]) || !std::isfinite(b.mean[i])) continue;
    ++shared;
    const double d = std::abs(a.mean[i] - b.mean[i]);
    if (worst_plain < 0 || d > max_abs) max_abs = d, worst_plain = int(i);
  }
  if (shared == 0) {
    m.not_compared = "no point finite in both";
    return m;
  }
  m.max_abs = max_abs;
  const int k = pc.worst_index >= 0 ? pc.worst_index : worst_plain;
  m.a = a.mean[k], m.b = b.mean[k], m.err_a = ea[k], m.err_b = eb[k];
  m.difference = m.a - m.b;
  m.difference_err = combined_error(m.err_a, m.err_b);
  // Relative to the profile's scale (its largest |value| on either side), not to the
  // point's own value: a velocity profile crosses zero at the hopper's edges.
  double scale = 0;
  for (std::size_t i = 0; i < a.mean.size(); ++i)
    if (std::isfinite(a.mean[i]) && std::isfinite(b.mean[i]))
      scale = std::max({scale, std::abs(a.mean[i]), std::abs(b.mean[i])});
  m.relative = scale > 0 ? max_abs / scale : 0.0;
  if (pc.ndf > 0) {
    m.z = std::abs(pc.worst_pull), m.p_value = pc.p_value;
    m.test = fmt::format("chi2/ndf = {:.3g}/{}, p = {:.3g}; worst {} = {:.4g} {} (pull {:.3g})", pc.chi2, pc.ndf,
                         pc.p_value, a.x_name, a.x[k], a.x_unit, pc.worst_pull);
  } else {
    m.test = fmt::format("no error bars: max |difference| {:.3g} at {} = {:.4g} {}", max_abs, a.x_name, a.x[k],
                         a.x_unit);
  }
  return m;
}

Metric compare_field(const std::string& name, const FieldSet& a, const FieldSet& b, std::size_t ia,
                     std::size_t ib) {
  Metric m;
  m.name = name, m.kind = MetricKind::field;
  if (a.nx != b.nx || a.ny != b.ny || a.x0_mm != b.x0_mm || a.y0_mm != b.y0_mm || a.cell_mm != b.cell_mm) {
    m.not_compared = fmt::format("grids differ ({} x {} cells of {} mm from ({}, {}) mm against {} x {} of {} mm "
                                 "from ({}, {}) mm)",
                                 a.nx, a.ny, a.cell_mm, a.x0_mm, a.y0_mm, b.nx, b.ny, b.cell_mm, b.x0_mm, b.y0_mm);
    return m;
  }
  const auto& va = a.arrays[ia];
  const auto& vb = b.arrays[ib];
  const FieldComparison fc = compare_fields(va, vb, a.nx, a.ny);
  if (fc.cells == 0) {
    m.not_compared = "no cell finite in both";
    return m;
  }
  double sum_a = 0, sum_b = 0, ss_mid = 0;
  for (std::size_t i = 0; i < va.size(); ++i) {
    if (!std::isfinite(va[i]) || !std::isfinite(vb[i])) continue;
    sum_a += va[i], sum_b += vb[i];
    const double mid = 0.5 * (va[i] + vb[i]);
    ss_mid += mid * mid;
  }
  m.a = sum_a / fc.cells, m.b = sum_b / fc.cells, m.difference = m.a - m.b;
  m.relative = relative_difference(m.a, m.b);
  m.rms = fc.rms, m.max_abs = fc.max_abs;
  const double rms_mid = std::sqrt(ss_mid / fc.cells);
  m.rel_rms = rms_mid > 0 ? fc.rms / rms_mid : (fc.rms == 0 ? 0.0 : INFINITY);
  m.test = fmt::format("RMS {:.3g} ({:.3g} relative), max {:.3g} at cell ({}, {}); {} cells", fc.rms, m.rel_rms,
                       fc.max_abs, fc.max_ix, fc.max_iy, fc.cells);
  // With an error map for this array on both sides, chi^2 over the cells as well.
  const std::string err_name = a.names[ia] + "_stderr";
  const auto ea = std::find(a.names.begin(), a.names.end(), err_name);
  const auto eb = std::find(b.names.begin(), b.names.end(), err_name);
  if (ea != a.names.end() && eb != b.names.end()) {
    const ProfileComparison pc =
        compare_profiles(va, a.arrays[ea - a.names.begin()], vb, b.arrays[eb - b.names.begin()]);
    if (pc.ndf > 0) {
      m.z = std::abs(pc.worst_pull), m.p_value = pc.p_value;
      m.test += fmt::format("; chi2/ndf = {:.3g}/{}, p = {:.3g}, worst pull {:.3g}", pc.chi2, pc.ndf, pc.p_value,
                            pc.worst_pull);
    }
  }
  return m;
}

std::vector<Metric> compare_sizes(const std::string& name, const std::vector<double>& a,
                                  const std::vector<double>& b) {
  Metric ks_m, mean_m;
  ks_m.name = name, ks_m.kind = MetricKind::distribution, ks_m.unit = "grains";
  mean_m.name = name + ".mean", mean_m.kind = MetricKind::estimate, mean_m.unit = "grains";
  if (a.size() < 2 || b.size() < 2) {
    ks_m.not_compared = mean_m.not_compared = fmt::format("too few avalanches ({} and {}; 2 needed)", a.size(), b.size());
    return {ks_m, mean_m};
  }
  const KsTest ks = ks_two_sample(a, b);
  ks_m.p_value = ks.p_value;
  ks_m.a = double(a.size()), ks_m.b = double(b.size());
  ks_m.difference = ks.d;
  ks_m.test = fmt::format("Kolmogorov-Smirnov: D = {:.3g}, p = {:.3g} ({}; A, B = counts)", ks.d, ks.p_value,
                          ks.exact ? "exact" : "asymptotic");
  Estimate ea, eb;
  const MeanError ma = mean_and_stderr(a), mb = mean_and_stderr(b);  // measure/stats: the one rule
  ea.mean = ma.mean, ea.stderr_ = ma.stderr_, eb.mean = mb.mean, eb.stderr_ = mb.stderr_;
  ea.blocks = int(a.size()), eb.blocks = int(b.size());  // n sizes: dof n - 1
  ea.unit = eb.unit = "grains";
  mean_m = compare_estimate(name + ".mean", ea, eb);
  return {ks_m, mean_m};
}

void compare_runs(const RunData& a, const RunData& b, const std::string& row, Comparison& out) {
  add_provenance(a.results, b.results, row, out);
  const auto& ra = a.results.measurements;
  const auto& rb = b.results.measurements;
  auto push = [&](Metric m) {
    m.row = row;
    out.metrics.push_back(std::move(m));
  };
  std::set<std::string> only;
  for (const auto& [name, ma] : ra)
    if (!rb.contains(name)) only.insert(name + " (A only)");
  for (const auto& [name, mb] : rb)
    if (!ra.contains(name)) only.insert(name + " (B only)");
  for (const auto& o : only) out.notes.push_back((row.empty() ? "" : row + ": ") + "measurement " + o);

  for (const auto& [name, ma] : ra) {
    const auto it = rb.find(name);
    if (it == rb.end()) continue;
    const Measurement& mb = it->second;
    for (const auto& [k, ea] : ma.estimates)
      if (mb.estimates.contains(k)) push(compare_estimate(name + "." + k, ea, mb.estimates.at(k)));
    for (const auto& [k, va] : ma.values)
      if (mb.values.contains(k)) push(compare_value(name + "." + k, va, mb.values.at(k)));
    for (const auto& [k, pa] : ma.profiles) {
      if (!mb.profiles.contains(k)) continue;
      const Profile& pb = mb.profiles.at(k);
      push(compare_profile(name + "." + k, pa, pb));
      if (pa.x == pb.x) out.profiles.push_back({row, name + "." + k, pa, pb});
    }
    for (const auto& [k, sa] : ma.series) {
      if (!mb.series.contains(k)) continue;
      const auto& vb = mb.series.at(k).values;
      Metric m = compare_series(name + "." + k + ".series", a.results.t_s, sa.values, b.results.t_s, vb);
      m.unit = sa.unit;
      push(std::move(m));
      out.series.push_back({row, name + "." + k, sa.unit, a.results.t_s, sa.values, b.results.t_s, vb});
    }
    if (name == "fields" && ma.extra.contains("file") && mb.extra.contains("file")) {
      // A results.json copied without its fields.bin: the rest is still compared (io/fields_io.hpp).
      std::string missing;
      for (const auto& [m, dir] : {std::pair{&ma, &a.dir}, std::pair{&mb, &b.dir}}) {
        const auto file = fields_file(*m, *dir);
        std::error_code ec;
        if (!file.empty() && !std::filesystem::exists(file, ec) && (m == &ma || *dir != a.dir))  // once per file
          missing += fmt::format("{}{} missing beside {}", missing.empty() ? "" : "; ", file.filename().string(),
                                 (*dir / "results.json").string());
      }
      if (!missing.empty()) {
        out.notes.push_back(fmt::format("{}{}: field metrics not compared", row.empty() ? "" : row + ": ", missing));
        continue;
      }
      const FieldSet fa = read_field_set(ma, a.dir), fb = read_field_set(mb, b.dir);
      // Two force maps of different per-grain scalars (measure/fields.hpp) are not one quantity.
      const std::string scalar_a = field_force_scalar(ma), scalar_b = field_force_scalar(mb);
      if (scalar_a != scalar_b)
        out.notes.push_back(fmt::format("{}fields.force_mS_gstar not compared: A's force map is {}, B's {} "
                                        "(fields.extra.force_scalar; absent: sum_all_contacts, results before "
                                        "issue 18)",
                                        row.empty() ? "" : row + ": ", scalar_a, scalar_b));
      for (std::size_t i = 0; i < fa.names.size(); ++i) {
        const auto j = std::find(fb.names.begin(), fb.names.end(), fa.names[i]);
        if (j == fb.names.end()) continue;
        const std::size_t ib = std::size_t(j - fb.names.begin());
        if (fa.names[i] == "force_mS_gstar" && scalar_a != scalar_b) {
          Metric m;
          m.name = "fields." + fa.names[i], m.kind = MetricKind::field;
          m.not_compared = fmt::format("different force scalars ({} against {})", scalar_a, scalar_b);
          push(std::move(m));
          continue;
        }
        Metric m = compare_field("fields." + fa.names[i], fa, fb, i, ib);
        if (m.not_compared.empty())
          out.fields.push_back({row, m.name, fa.nx, fa.ny, fa.x0_mm, fa.y0_mm, fa.cell_mm, fa.arrays[i], fb.arrays[ib]});
        push(std::move(m));
      }
    }
    if (name == "clogging") {
      const auto sa = avalanche_sizes(ma, (a.dir / "results.json").string());
      const auto sb = avalanche_sizes(mb, (b.dir / "results.json").string());
      if (ma.extra.contains("avalanche_sizes") && mb.extra.contains("avalanche_sizes")) {
        for (auto& m : compare_sizes("clogging.avalanche_sizes", sa, sb)) push(std::move(m));
        out.sizes.push_back({row, "clogging.avalanche_sizes", sa, sb});
      }
      compare_arch_rates(a, b, row, out);
    }
  }
}

namespace {

RunData read_run(const std::string& path) {
  RunData r;
  r.results = read_results(path);
  r.dir = std::filesystem::is_directory(path) ? std::filesystem::path(path) : std::filesystem::path(path).parent_path();
  if (r.dir.empty()) r.dir = ".";
  return r;
}

}  // namespace

Comparison compare_paths(const std::string& path_a, const std::string& path_b) {
  Comparison c;
  c.label_a = path_a, c.label_b = path_b;
  for (const auto& p : {path_a, path_b})
    if (!std::filesystem::exists(p)) throw InputError(fmt::format("{}: no such file or directory", p));
  const bool sweep_a = is_sweep_dir(path_a), sweep_b = is_sweep_dir(path_b);
  if (sweep_a != sweep_b)
    throw InputError(fmt::format("{}: a sweep directory (table.json) cannot be compared with the single run {}",
                                 sweep_a ? path_a : path_b, sweep_a ? path_b : path_a));
  if (sweep_a) {
    compare_sweeps(path_a, path_b, c);
  } else {
    const RunData a = read_run(path_a), b = read_run(path_b);
    c.engine_a = a.results.engine, c.engine_b = b.results.engine;
    compare_runs(a, b, "", c);
    // Which error the verdicts rest on (issue 20): two runs carry their block errors only.
    c.notes.push_back("errors: each run's own blocks (one pile, one trajectory each); they miss the pile-to-pile "
                      "scatter (6 piles of one scene: 3.5 %, about 2x a run's block error, data/crosscheck/lammps) "
                      "unless A and B share the pile; for errors over piles compare two sweeps with replicas = N");
  }
  if (c.metrics.empty())
    throw InputError(fmt::format("{} and {}: nothing in common to compare (no measurement shared)", path_a, path_b));
  return c;
}

std::string default_tolerance_set(const Comparison& c) {
  bool same_engine = true, same_scene = true;
  for (const auto& p : c.provenance) {
    if (p.what == "engine") same_engine = same_engine && p.equal;
    if (p.what == "scene sha256") same_scene = same_scene && p.equal;
  }
  if (!same_engine) return "dem_vs_box2d";
  return same_scene ? "regression" : "timestep";
}

}  // namespace hopper

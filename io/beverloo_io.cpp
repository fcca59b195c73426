#include "io/beverloo_io.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/input_error.hpp"
#include "io/json_file.hpp"

namespace hopper {

using nlohmann::json;

std::string BeverlooFitRecord::group() const {
  return fmt::format("{} X_B {:g} gamma {:g} d {:g} mm", engine, x_b, size_ratio, d_mm);
}

namespace {

json refit_json(const std::optional<BeverlooRefit>& r) {
  if (!r) return nullptr;
  return {{"dropped_outlet_mm", json_number(r->dropped_outlet_mm)},
          {"c", json_number(r->c)},
          {"c_err", json_number(r->c_err)},
          {"k", json_number(r->k)},
          {"k_err", json_number(r->k_err)},
          {"chi2", json_number(r->chi2)},
          {"ndf", r->ndf},
          {"p_value", json_number(r->p_value)},
          {"points", r->points},
          {"k_lo", json_number(r->k_lo)},
          {"k_hi", json_number(r->k_hi)},
          {"failed", r->failed}};
}

std::optional<BeverlooRefit> read_refit(const json& f, const char* key) {
  if (!f.contains(key) || !f[key].is_object()) return std::nullopt;
  const json& j = f[key];
  auto num = [&](const char* k) { return number_or_nan(j.value(k, json())); };
  BeverlooRefit r;
  r.dropped_outlet_mm = num("dropped_outlet_mm"), r.c = num("c"), r.c_err = num("c_err");
  r.k = num("k"), r.k_err = num("k_err"), r.chi2 = num("chi2"), r.p_value = num("p_value");
  r.ndf = j.value("ndf", 0), r.points = j.value("points", 0);
  r.k_lo = num("k_lo"), r.k_hi = num("k_hi"), r.failed = j.value("failed", "");
  return r;
}

std::string bound(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : std::string("open"); }

std::string interval(double lo, double hi) { return fmt::format("[{}, {}]", bound(lo), bound(hi)); }

}  // namespace

std::string beverloo_summary(const BeverlooFitRecord& f) {
  std::string s = fmt::format("Beverloo {}: k = {:.3f} +- {:.3f}", f.group(), f.k, f.k_err);
  if (std::isfinite(f.k_profile)) s += fmt::format(", 95 % profile {} (minimum {:.3f})", interval(f.k_lo, f.k_hi), f.k_profile);
  s += fmt::format("; chi2/ndf = {:.2f}/{} (p {:.3g})", f.chi2, f.ndf, f.p_value);
  if (!f.error_used.empty()) s += fmt::format("; errors: {}", f.error_used);
  if (f.drop_smallest) {
    const auto& d = *f.drop_smallest;
    s += d.failed.empty() ? fmt::format("; without D = {:g} mm: k = {:.3f} +- {:.3f} {}", d.dropped_outlet_mm, d.k,
                                        d.k_err, interval(d.k_lo, d.k_hi))
                          : fmt::format("; without D = {:g} mm: {}", d.dropped_outlet_mm, d.failed);
  }
  if (f.key_area) {
    const auto& a = *f.key_area;
    s += a.failed.empty() ? fmt::format("; key-area Q: k = {:.3f} +- {:.3f} {}, chi2/ndf = {:.2f}/{} (p {:.3g})", a.k,
                                        a.k_err, interval(a.k_lo, a.k_hi), a.chi2, a.ndf, a.p_value)
                          : fmt::format("; key-area Q: {}", a.failed);
  }
  return s;
}

void write_beverloo(const std::string& path, const std::vector<BeverlooFitRecord>& fits) {
  json arr = json::array();
  for (const auto& b : fits) {
    json ex = json::array();
    for (const auto& e : b.excluded) ex.push_back({{"outlet_mm", e.outlet_mm}, {"reason", e.reason}});
    json fe = nullptr;
    if (b.free_exponent)
      fe = {{"n", b.free_exponent->n}, {"n_err", b.free_exponent->n_err}, {"k", b.free_exponent->k},
            {"k_err", b.free_exponent->k_err}, {"converged", b.free_exponent->converged}};
    arr.push_back({{"engine", b.engine}, {"x_b", b.x_b}, {"size_ratio", b.size_ratio}, {"d_mm", b.d_mm},
                   {"c", b.c}, {"c_err", b.c_err}, {"k", b.k}, {"k_err", b.k_err}, {"cov_c_k", b.cov_c_k},
                   {"chi2", b.chi2}, {"ndf", b.ndf}, {"p_value", b.p_value}, {"points", b.points},
                   {"q_unit", kBeverlooQUnit}, {"c_unit", kBeverlooCUnit}, {"excluded", ex},
                   {"free_exponent", fe}, {"error_used", b.error_used}, {"k_profile", json_number(b.k_profile)},
                   {"k_lo", json_number(b.k_lo)}, {"k_hi", json_number(b.k_hi)},
                   {"drop_smallest", refit_json(b.drop_smallest)}, {"key_area", refit_json(b.key_area)}});
  }
  write_json_file(path, json{{"fits", arr}});
}

std::vector<BeverlooFitRecord> read_beverloo(const std::string& path) {
  const json j = read_json_file(path, "the Beverloo fits");
  if (!j.is_object() || !j.contains("fits") || !j["fits"].is_array())
    throw InputError(fmt::format("{}: expected {{\"fits\": [...]}} (the format `hopper sweep` writes; "
                                 "io/beverloo_io.hpp)",
                                 path));
  std::vector<BeverlooFitRecord> out;
  for (std::size_t i = 0; i < j["fits"].size(); ++i) {
    const json& f = j["fits"][i];
    BeverlooFitRecord b;
    try {
      b.engine = f.at("engine").get<std::string>();
      b.x_b = f.at("x_b").get<double>(), b.size_ratio = f.at("size_ratio").get<double>();
      b.d_mm = f.at("d_mm").get<double>();
      b.c = f.at("c").get<double>(), b.c_err = f.at("c_err").get<double>();
      b.k = f.at("k").get<double>(), b.k_err = f.at("k_err").get<double>();
      b.cov_c_k = number_or_nan(f.value("cov_c_k", json()));
      b.chi2 = number_or_nan(f.value("chi2", json())), b.p_value = number_or_nan(f.value("p_value", json()));
      b.ndf = f.value("ndf", 0), b.points = f.value("points", 0);
      for (const auto& e : f.value("excluded", json::array()))
        b.excluded.push_back({e.at("outlet_mm").get<double>(), e.at("reason").get<std::string>()});
      b.error_used = f.value("error_used", "");
      b.k_profile = number_or_nan(f.value("k_profile", json()));
      b.k_lo = number_or_nan(f.value("k_lo", json())), b.k_hi = number_or_nan(f.value("k_hi", json()));
      b.drop_smallest = read_refit(f, "drop_smallest"), b.key_area = read_refit(f, "key_area");
      if (f.contains("free_exponent") && f["free_exponent"].is_object()) {
        const json& e = f["free_exponent"];
        b.free_exponent = BeverlooFreeExponent{e.at("n").get<double>(), e.at("n_err").get<double>(),
                                               e.at("k").get<double>(), e.at("k_err").get<double>(),
                                               e.value("converged", false)};
      }
    } catch (const json::exception& e) {
      throw InputError(fmt::format("{}: fits[{}]: {} (needs engine, x_b, size_ratio, d_mm, c, c_err, k, k_err as "
                                   "numbers; io/beverloo_io.hpp)",
                                   path, i, e.what()));
    }
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace hopper

#include "io/beverloo_io.hpp"

#include <fmt/format.h>

#include "core/input_error.hpp"
#include "io/json_file.hpp"

namespace hopper {

using nlohmann::json;

std::string BeverlooFitRecord::group() const {
  return fmt::format("{} X_B {:g} gamma {:g} d {:g} mm", engine, x_b, size_ratio, d_mm);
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
                   {"free_exponent", fe}});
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

// beverloo.json, the one format of a sweep's Beverloo fits (written by the sweep merge,
// study/sweep_table.cpp; read by `hopper compare` and, in Python, by
// scripts/hopperplot): {"fits": [{"engine", "x_b", "size_ratio", "d_mm", "c", "c_err",
// "k", "k_err", "cov_c_k", "chi2", "ndf", "p_value", "points", "q_unit", "c_unit",
// "excluded": [{"outlet_mm", "reason"}], "free_exponent": null | {"n", "n_err", "k",
// "k_err", "converged"}}]}: one fit per group of runs that differ only in the outlet
// (measure/beverloo_fit.hpp: Q = C sqrt(g*) (D - k d)^1.5, Q in m_S/s).
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace hopper {

struct BeverlooFreeExponent {
  double n = 0, n_err = 0, k = 0, k_err = 0;
  bool converged = false;
};

struct BeverlooExcluded {
  double outlet_mm = 0;
  std::string reason;
};

struct BeverlooFitRecord {
  std::string engine;
  double x_b = 0, size_ratio = 0, d_mm = 0;
  double c = 0, c_err = 0, k = 0, k_err = 0, cov_c_k = 0, chi2 = 0, p_value = 0;
  int ndf = 0, points = 0;
  std::vector<BeverlooExcluded> excluded;
  std::optional<BeverlooFreeExponent> free_exponent;
  // "engine X_B x gamma g d d_mm": what names the group in a comparison.
  std::string group() const;
};

inline constexpr const char* kBeverlooQUnit = "m_S/s";
inline constexpr const char* kBeverlooCUnit = "m_S/s / (sqrt(m/s^2) m^1.5)";

void write_beverloo(const std::string& path, const std::vector<BeverlooFitRecord>& fits);
// InputError naming the file and the fit for anything but the format above.
std::vector<BeverlooFitRecord> read_beverloo(const std::string& path);

}  // namespace hopper

// beverloo.json, the one format of a sweep's Beverloo fits (written by the sweep merge,
// study/sweep_table.cpp; read by `hopper compare` and, in Python, by
// scripts/hopperplot): {"fits": [{"engine", "x_b", "size_ratio", "d_mm", "c", "c_err",
// "k", "k_err", "cov_c_k", "chi2", "ndf", "p_value", "points", "q_unit", "c_unit",
// "excluded": [{"outlet_mm", "reason"}], "free_exponent": null | {"n", "n_err", "k",
// "k_err", "converged"}}]}: one fit per group of runs that differ only in the outlet
// (measure/beverloo_fit.hpp: Q = C sqrt(g*) (D - k d)^1.5, Q in m_S/s). Since issue 20
// also "error_used", "k_profile", "k_lo", "k_hi" (the 95 % profile-likelihood interval),
// "drop_smallest" and "key_area": null | {"dropped_outlet_mm", "c", "c_err", "k", "k_err",
// "chi2", "ndf", "p_value", "points", "k_lo", "k_hi", "failed"}; older files read without.
#pragma once
#include <cmath>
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

// A refit of the group: without its smallest flowing outlet, or of the key-area Q.
struct BeverlooRefit {
  double dropped_outlet_mm = NAN;  // drop_smallest: the outlet left out
  double c = NAN, c_err = NAN, k = NAN, k_err = NAN, chi2 = NAN, p_value = NAN;
  int ndf = 0, points = 0;
  double k_lo = NAN, k_hi = NAN;   // its profile-likelihood interval
  std::string failed;              // "": fitted; else why not
};

struct BeverlooFitRecord {
  std::string engine;
  double x_b = 0, size_ratio = 0, d_mm = 0;
  double c = 0, c_err = 0, k = 0, k_err = 0, cov_c_k = 0, chi2 = 0, p_value = 0;
  int ndf = 0, points = 0;
  std::vector<BeverlooExcluded> excluded;
  std::optional<BeverlooFreeExponent> free_exponent;
  // Issue 20 (absent in older files: NaN, "", nullopt). Which error the points carried:
  // the pooled errors of io/replica_pool_record.hpp, "between_replicas" when all points
  // used it, else each kind with its count ("block_one_pile x 4").
  std::string error_used;
  // k's 95 % interval from the profile likelihood (measure/beverloo_profile.hpp), the
  // profile's own minimum k_profile (the fit in Q); NaN bound: open on that side.
  double k_profile = NAN, k_lo = NAN, k_hi = NAN;
  std::optional<BeverlooRefit> drop_smallest;  // >= 4 points: k without the smallest outlet
  std::optional<BeverlooRefit> key_area;       // the key-area Q fitted the same way
  double chi2_per_ndf() const { return ndf > 0 ? chi2 / ndf : NAN; }
  // "engine X_B x gamma g d d_mm": what names the group in a comparison.
  std::string group() const;
};

inline constexpr const char* kBeverlooQUnit = "m_S/s";
inline constexpr const char* kBeverlooCUnit = "m_S/s / (sqrt(m/s^2) m^1.5)";

void write_beverloo(const std::string& path, const std::vector<BeverlooFitRecord>& fits);
// One line of a fit for the terminal and table.md: k with its error and profile interval,
// chi^2/ndf and p, the error the points carried, the refits.
std::string beverloo_summary(const BeverlooFitRecord& f);
// InputError naming the file and the fit for anything but the format above.
std::vector<BeverlooFitRecord> read_beverloo(const std::string& path);

}  // namespace hopper

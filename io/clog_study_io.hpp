// clogging_study.json, the summary of a clogging study (study/clog_study.cpp writes it;
// `hopper compare` reads it here; the Python figures read it in scripts/hopperplot):
// {"rows": [one per finished run], "fits": [one per engine and X_B: <s> against D/d by
// both laws of measure/avalanche_stats]}. A row's "dir" is its run directory relative
// to the study's folder (older files have none: the run is the folder "name" beside the
// file); it is resolved as the sweep table's are (io/sweep_table_io.hpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hopper {

struct ClogStudyRow {
  std::string name, engine, dir;  // dir: written relative to the study folder; read: resolved
  double big_mass_fraction = 0, d_over_dm = 0;
  double avalanches = 0, clogs = 0;
  double mean_size = NAN, mean_size_ci_lower = NAN, mean_size_ci_upper = NAN, mean_size_stderr = NAN;
  double rel_error = NAN, tail_scale = NAN, tail_scale_err = NAN;
  double clog_probability = NAN, clog_probability_lower = NAN, clog_probability_upper = NAN;  // per grain
  double flow_rate = NAN;  // m_S/s
  double wall_s = 0, sim_s = 0, wall_per_avalanche_s = 0;
  bool reached_target = false;
  std::string stopped_at;  // "N", "target" or "cap"
  std::vector<std::int64_t> avalanche_sizes;
};

struct ClogPowerLawFit {  // <s> = a (r_c - D/d)^-gamma
  double a = 0, a_err = 0, r_c = 0, r_c_err = 0, gamma = 0, gamma_err = 0, chi2 = 0, p_value = NAN;
  int ndf = 0;
  bool r_c_at_bound = false;
};

struct ClogExponentialFit {  // <s> = b exp(a (D/d)^2)
  double b = 0, b_err = 0, a = 0, a_err = 0, chi2 = 0, p_value = NAN;
  int ndf = 0;
};

struct ClogStudyFit {
  std::string engine;
  double big_mass_fraction = 0;
  std::size_t points = 0;
  std::optional<ClogPowerLawFit> power_law;
  std::optional<ClogExponentialFit> exponential;
  std::string summary, error;  // error: why there is no fit
};

struct ClogStudyFile {
  std::vector<ClogStudyRow> rows;
  std::vector<ClogStudyFit> fits;
};

void write_clog_study(const std::string& path, const ClogStudyFile& f);
// `path`: the file or its folder. InputError naming the file and the row.
ClogStudyFile read_clog_study(const std::string& path);

}  // namespace hopper

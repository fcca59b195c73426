#include "study/slurm_settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "core/input_error.hpp"

namespace hopper {
namespace {

constexpr const char* kTimeFormats = "MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS, e.g. 90 or 1-12:00:00";

bool all_digits(const std::string& s, std::size_t max_len) {
  return !s.empty() && s.size() <= max_len &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep)
      out.emplace_back();
    else
      out.back().push_back(c);
  }
  return out;
}

// Shell- and line-safe: the values go into #SBATCH lines and sbatch's command line.
bool plain(const std::string& s) {
  return std::none_of(s.begin(), s.end(), [](unsigned char c) { return std::iscntrl(c) != 0; });
}

}  // namespace

long slurm_time_s(const std::string& value, const std::string& where) {
  auto bad = [&]() -> long {
    throw InputError(fmt::format("{}: '{}' is not a Slurm time limit ({}; above 0)", where, value, kTimeFormats));
  };
  const auto dash = split(value, '-');
  if (dash.size() > 2) bad();
  const bool days = dash.size() == 2;
  const auto f = split(dash.back(), ':');
  if (f.size() > 3 || (!days && f.empty())) bad();
  for (std::size_t k = 0; k < f.size(); ++k)
    if (!all_digits(f[k], k == 0 && !days ? 7 : 2)) bad();  // the leading field may be long (90 minutes)
  if (days && !all_digits(dash[0], 4)) bad();
  std::vector<long> v;
  for (const auto& s : f) v.push_back(std::stol(s));
  long s = 0;
  if (days) {  // D-HH[:MM[:SS]]
    if (v[0] > 23 || (v.size() > 1 && v[1] > 59) || (v.size() > 2 && v[2] > 59)) bad();
    s = std::stol(dash[0]) * 86400 + v[0] * 3600 + (v.size() > 1 ? v[1] * 60 : 0) + (v.size() > 2 ? v[2] : 0);
  } else if (v.size() == 1) {  // MM
    s = v[0] * 60;
  } else if (v.size() == 2) {  // MM:SS
    if (v[1] > 59) bad();
    s = v[0] * 60 + v[1];
  } else {  // HH:MM:SS
    if (v[1] > 59 || v[2] > 59) bad();
    s = v[0] * 3600 + v[1] * 60 + v[2];
  }
  if (s <= 0) bad();
  return s;
}

void check_slurm_mem(const std::string& value, const std::string& where) {
  std::string n = value;
  if (!n.empty() && std::string("KMGT").find(n.back()) != std::string::npos) n.pop_back();
  if (!all_digits(n, 12) || n[0] == '0')
    throw InputError(fmt::format("{}: '{}' is not a Slurm memory size (a positive integer with K, M, G or T; "
                                 "megabytes without: e.g. 4G or 800M)",
                                 where, value));
}

void check_slurm_name(const std::string& value, const std::string& where) {
  const bool ok = !value.empty() && std::all_of(value.begin(), value.end(), [](unsigned char c) {
    return std::isalnum(c) != 0 || c == '_' || c == '-' || c == '.' || c == ',';
  });
  if (!ok)
    throw InputError(fmt::format("{}: '{}' must be a Slurm name: letters, digits, '_', '-', '.' (',' between several)",
                                 where, value));
}

void check_slurm_directive(const std::string& value, const std::string& where) {
  if (value.rfind("#SBATCH", 0) == 0)
    throw InputError(fmt::format("{}: '{}': give the line's content without '#SBATCH', e.g. \"--qos=long\"", where, value));
  if (value.size() < 2 || value[0] != '-' || !plain(value))
    throw InputError(fmt::format("{}: '{}' must be one sbatch option on one line, e.g. \"--qos=long\"", where, value));
  // The arrays must match the job lists, and the folder is HOPPER_WORK (submit.sh).
  for (const char* own : {"--array", "-a", "--chdir", "-D"})
    if (value == own || value.rfind(std::string(own) + (own[1] == '-' ? "=" : ""), 0) == 0)
      throw InputError(fmt::format("{}: '{}': {} is set by the emitted scripts", where, value, own));
}

void check_slurm_settings(const SlurmSettings& s, const std::string& file) {
  struct Limit {
    const std::string& value;
    const char *key, *flag;
  };
  for (const Limit& l : {Limit{s.time, "time", "time"}, Limit{s.pile_time, "pile_time", "pile-time"}}) {
    if (l.value.empty()) continue;
    const long limit = slurm_time_s(l.value, fmt::format("{}: slurm.{} (or --slurm-{})", file, l.key, l.flag));
    if (s.signal_lead_s >= limit)
      throw InputError(fmt::format("{}: slurm.signal_lead_s (or --slurm-signal-lead): {} s must be shorter than the "
                                   "time limit slurm.{} = {} ({} s), or the job is signalled as it starts",
                                   file, s.signal_lead_s, l.key, l.value, limit));
  }
}

}  // namespace hopper

// What an emitted Slurm sweep asks the scheduler for (`hopper sweep --emit slurm`): the
// sweep file's [slurm] table, then the command line's --slurm-* flags over it.
//
//   [slurm]
//   time = "12:00:00"          # each run's limit: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS
//   pile_time = "1:00:00"      # each pile's limit (default: time)
//   mem = "4G"                 # per job: an integer with K, M, G or T (megabytes without)
//   partition = "compute"
//   account = "proj42"
//   directives = ["--qos=long", "--constraint=avx2"]   # raw #SBATCH lines, every job
//   signal_lead_s = 120        # TERM this long before the limit: checkpoint, requeue, resume
//   max_requeues = 10          # a task stopped at its limit more often than this fails
//
// Each string is checked here, whichever side gave it (the integers by their range, in
// sweep_file.cpp and the flags); an error names the file and the key (or the flag) and the limit.
#pragma once
#include <string>
#include <vector>

namespace hopper {

struct SlurmSettings {
  std::string time, pile_time, mem, partition, account;  // "": not asked for (the site's default)
  std::vector<std::string> directives;                   // #SBATCH line contents, after ours
  int signal_lead_s = 120;   // Slurm signals up to 60 s early; the checkpoint takes a step
  int max_requeues = 10;
};

// Each throws InputError "WHERE: why (the limit)"; WHERE is "FILE: slurm.KEY" or "--slurm-FLAG".
// A time limit in Slurm's formats, in seconds.
long slurm_time_s(const std::string& value, const std::string& where);
void check_slurm_mem(const std::string& value, const std::string& where);
void check_slurm_name(const std::string& value, const std::string& where);  // partition, account
void check_slurm_directive(const std::string& value, const std::string& where);

// After both sides are in: the lead must leave part of each limit to run in.
void check_slurm_settings(const SlurmSettings& s, const std::string& file);

}  // namespace hopper

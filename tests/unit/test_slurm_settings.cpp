// Slurm's time-limit formats as sbatch --time reads them, and the values refused.
#include <gtest/gtest.h>

#include "core/input_error.hpp"
#include "study/slurm_settings.hpp"

namespace hopper {
namespace {

TEST(SlurmSettings, TimeLimitsInEverySlurmFormat) {
  EXPECT_EQ(slurm_time_s("90", "t"), 90 * 60);                  // MM
  EXPECT_EQ(slurm_time_s("5:30", "t"), 5 * 60 + 30);            // MM:SS
  EXPECT_EQ(slurm_time_s("12:00:00", "t"), 12 * 3600);          // HH:MM:SS
  EXPECT_EQ(slurm_time_s("2-12", "t"), 2 * 86400 + 12 * 3600);  // D-HH
  EXPECT_EQ(slurm_time_s("1-0:30", "t"), 86400 + 30 * 60);      // D-HH:MM
  EXPECT_EQ(slurm_time_s("1-02:03:04", "t"), 86400 + 2 * 3600 + 3 * 60 + 4);  // D-HH:MM:SS
}

TEST(SlurmSettings, BadTimeLimitsNameWhereAndTheFormats) {
  for (const char* bad : {"", "0", "0:00", "1:2:3:4", "1:60", "1-24", "1-2-3", "-5", "1h", "1-", ":30", "1:2:60"}) {
    try {
      slurm_time_s(bad, "s.toml: slurm.time");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("s.toml: slurm.time: '" + std::string(bad) + "' is not a Slurm time limit (MM, "),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(SlurmSettings, MemoryNamesAndDirectives) {
  for (const char* ok : {"4G", "800M", "1024", "2T", "512K"}) EXPECT_NO_THROW(check_slurm_mem(ok, "m")) << ok;
  for (const char* bad : {"", "0", "4GB", "G", "-1G", "1.5G", "04G"}) EXPECT_THROW(check_slurm_mem(bad, "m"), InputError) << bad;
  EXPECT_NO_THROW(check_slurm_name("gpu,cpu", "p"));
  for (const char* bad : {"", "a b", "a;b", "$(x)"}) EXPECT_THROW(check_slurm_name(bad, "p"), InputError) << bad;
  for (const char* ok : {"--qos=long", "-C avx2", "--gres=gpu:1", "--array-like"}) EXPECT_NO_THROW(check_slurm_directive(ok, "d")) << ok;
  for (const char* bad : {"qos=long", "#SBATCH --qos=long", "--array=1-4", "--chdir=/x", "-D /x", "-a 1-3", "--qos=a\nb"})
    EXPECT_THROW(check_slurm_directive(bad, "d"), InputError) << bad;
}

TEST(SlurmSettings, TheSignalLeadMustFallInsideTheLimit) {
  SlurmSettings s;
  s.time = "2";  // 120 s, the default lead
  EXPECT_THROW(check_slurm_settings(s, "f"), InputError);
  s.signal_lead_s = 119;
  EXPECT_NO_THROW(check_slurm_settings(s, "f"));
  s.pile_time = "1:30";
  EXPECT_THROW(check_slurm_settings(s, "f"), InputError);
}

}  // namespace
}  // namespace hopper

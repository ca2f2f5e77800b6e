// holocast bench --soak: a long stream of small computed frames into the null sink, and what the
// process holds (resident memory, open files) at a first reading and at the last frame; a short
// run here (bench --soak alone streams 20 000). stream --usage-every, which scripts/long-run
// reads. Validation layer on.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

#include "tests/cli_support.h"

namespace holocast {
namespace {

using test::cli;
using test::CliRun;
using test::slurp;



TEST(BenchSoak, ReportsFlatMemoryAndOpenFilesAsJson) {
  test::TempDir dir;
  const CliRun r = cli(dir, "bench --soak --frames 600 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["frames"], 600);
  EXPECT_EQ(j["frames_computed"], 600);  // the node moves every frame: none converged
  EXPECT_EQ(j["first_reading_frame"], 300);
  EXPECT_EQ(j["width"], 16);
  EXPECT_EQ(j["history_kept"], 256);
  EXPECT_GT(j["resident_bytes_first"].get<double>(), 0.0);
  EXPECT_LE(j["resident_growth_bytes"].get<double>(), 1e6);
  EXPECT_GT(j["open_files_first"].get<int>(), 0);
  EXPECT_EQ(j["open_files_last"], j["open_files_first"]);
  EXPECT_GT(j["frames_per_s"].get<double>(), 0.0);
  EXPECT_GE(j["frame_ms_max"].get<double>(), j["frame_ms_mean"].get<double>());
  EXPECT_EQ(j["flat"], true);
}

// stream --usage-every N: one line every N frames, the fields scripts/long-run reads.
TEST(StreamUsage, PrintsResidentMemoryOpenFilesAndThreadsEveryNFrames) {
  test::TempDir dir;
  const std::string scene = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
  const CliRun r = cli(dir, "stream '" + scene + "' --sink null --frames 25 --fps 30 --size 16x16 "
                            "--theta-step 0.5deg --fit 20mm --backend fast-cpu --usage-every 10");
  ASSERT_EQ(r.status, 0) << r.out;
  std::vector<std::string> usage;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("usage ", 0) == 0) usage.push_back(line);
  ASSERT_EQ(usage.size(), 2u) << r.out;
  for (size_t k = 0; k < usage.size(); ++k) {
    unsigned long long frame = 0, resident = 0;
    int files = 0, threads = 0;
    ASSERT_EQ(std::sscanf(usage[k].c_str(), "usage frame=%llu resident_bytes=%llu open_files=%d threads=%d",
                          &frame, &resident, &files, &threads),
              4)
        << usage[k];
    EXPECT_EQ(frame, 10 * (k + 1));
    EXPECT_GT(resident, 1000000u);
    EXPECT_GT(files, 2);    // stdin, stdout, stderr at least
    EXPECT_GE(threads, 3);  // the loop's own two workers beside the main thread
  }
}

}  // namespace
}  // namespace holocast

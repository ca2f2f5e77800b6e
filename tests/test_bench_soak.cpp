// holocast bench --soak: a long stream of small computed frames into the null sink, and what the
// process holds (resident memory, open files) at a first reading and at the last frame; a short
// run here (bench --soak alone streams 20 000). Validation layer on.
#include <gtest/gtest.h>

#include <cstdlib>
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

}  // namespace
}  // namespace holocast

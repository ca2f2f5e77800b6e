// The Khronos glTF-Validator test assets (tests/data/gltf-validator, Apache-2.0): about 370 small
// files, most broken in one deliberate way, each with the validator's report. Every file must
// import and flatten, or be refused with a holocast::Error of one non-empty line that names the
// file; nothing may crash, hang or throw anything else. Files the validator finds error-free must
// load, except those listed in kRefusedValidFiles with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "holocast/anim/scene_posing.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

using anim::buildSceneGeometry;
using anim::PlacementOptions;
namespace {

const std::filesystem::path kCorpus = std::filesystem::path(HOLOCAST_TEST_DATA) / "gltf-validator";

// Error-free files (numErrors == 0) that holocast refuses on purpose, relative to kCorpus, each
// with a part of the message it must be refused with.
const std::map<std::string, std::string> kRefusedValidFiles = {
    // glTF 2.0 §3.2: an asset whose minVersion is newer than the client's must not be loaded.
    {"base/data/asset/min_version_valid.gltf", "asset.minVersion: the asset needs glTF 2.1"},
    // Their meshes read a .gltf buffer without uri: there is no geometry data to import (the
    // validator checks the JSON and skips the data it does not have).
    {"base/data/root/named_objects.gltf", "buffers[0]: has no uri"},
    {"base/data/root/unused_objects.gltf", "buffers[0]: has no uri"},
    // tinygltf 2.7 refuses the whole file over an accessor whose type is none of the seven glTF
    // types, even an unused one (the validator only warns).
    {"base/data/accessor/unknown_type.gltf", "Unsupported `type` for accessor object"},
};

struct Outcome {
  bool loaded = false;
  std::string message;     // of the holocast::Error, when refused
  std::string unexpected;  // anything that is not a clean result
};

Outcome importAndFlatten(const std::string& path) {
  Outcome outcome;
  try {
    Scene scene = importGltf(path);
    buildSceneGeometry(scene, {});
    outcome.loaded = true;
  } catch (const Error& e) {
    outcome.message = e.what();
  } catch (const std::exception& e) {
    outcome.unexpected = std::string("threw a non-holocast exception: ") + e.what();
  } catch (...) {
    outcome.unexpected = "threw something that is not an exception";
  }
  return outcome;
}

std::vector<std::filesystem::path> corpusFiles() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kCorpus)) {
    std::string extension = entry.path().extension().string();
    if (entry.is_regular_file() && (extension == ".gltf" || extension == ".glb"))
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

int reportedErrors(const std::filesystem::path& file) {
  std::ifstream in(file.string() + ".report.json");
  if (!in) return -1;
  return nlohmann::json::parse(in).at("issues").at("numErrors").get<int>();
}

TEST(ValidatorCorpus, EveryFileLoadsOrIsRefusedWithOneLineNamingIt) {
  ASSERT_TRUE(std::filesystem::is_directory(kCorpus)) << kCorpus;
  std::vector<std::filesystem::path> files = corpusFiles();
  ASSERT_GT(files.size(), 300u);
  int loaded = 0, refused = 0;
  for (const std::filesystem::path& file : files) {
    const std::string relative = file.lexically_relative(kCorpus).generic_string();
    SCOPED_TRACE(relative);
    // A hang cannot be interrupted inside the importer: report it and end the process.
    std::future<Outcome> running = std::async(std::launch::async, importAndFlatten, file.string());
    if (running.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
      std::fprintf(stderr, "ValidatorCorpus: %s did not finish within 30 s\n", relative.c_str());
      std::fflush(stderr);
      std::_Exit(1);
    }
    Outcome outcome = running.get();
    EXPECT_TRUE(outcome.unexpected.empty()) << outcome.unexpected;
    if (outcome.loaded) {
      ++loaded;
    } else if (outcome.unexpected.empty()) {
      ++refused;
      EXPECT_FALSE(outcome.message.empty());
      EXPECT_EQ(outcome.message.find_first_of("\n\r"), std::string::npos) << outcome.message;
      EXPECT_NE(outcome.message.find(file.filename().string()), std::string::npos)
          << outcome.message;
    }
    const int errors = reportedErrors(file);
    EXPECT_GE(errors, 0) << "no validator report";
    const auto listed = kRefusedValidFiles.find(relative);
    const bool allowedToFail = listed != kRefusedValidFiles.end();
    if (errors == 0 && !allowedToFail) {
      EXPECT_TRUE(outcome.loaded) << "error-free file refused: " << outcome.message;
    }
    if (allowedToFail) {
      EXPECT_FALSE(outcome.loaded) << "listed in kRefusedValidFiles but loads: remove it";
      EXPECT_NE(outcome.message.find(listed->second), std::string::npos)
          << "refused for another reason than kRefusedValidFiles says: " << outcome.message;
    }
  }
  std::printf("[ corpus   ] %zu files: %d loaded, %d refused\n", files.size(), loaded, refused);
}

}  // namespace
}  // namespace holocast::cgh

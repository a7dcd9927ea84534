// The fuzzers' inputs replayed in the normal suite: every seed of fuzz/corpus/<name>/ is read
// (valid inputs, so without an Error), and every input kept in fuzz/regressions/<name>/ (one that
// crashed a harness before its fix) ends in visnav::Error, which the CLI turns into exit code 2.
// Crashing inputs that are valid once fixed are seeds: corpus/scenario/empty.yaml and
// no-perception-section.yaml threw YAML::InvalidNode; corpus/frames_csv/quoted.csv read back()
// of an empty vector (UBSan; only the sanitizer build sees that one).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "../../fuzz/targets.hpp"

namespace visnav::fuzz {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::function<void(const std::string&)>>& targets() {
  static const std::map<std::string, std::function<void(const std::string&)>> t{
      {"scenario", scenario},
      {"calibration", calibration},
      {"pfm", pfm},
      {"frames_csv", frames_csv},
      {"image", image},
      {"ros_map", ros_map},
      {"visual_map", visual_map}};
  return t;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Files of fuzz/<kind>/<name>/ (none if the folder does not exist).
std::vector<fs::path> inputs(const std::string& kind, const std::string& name) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(VISNAV_SOURCE_DIR) / "fuzz" / kind / name;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}

TEST(FuzzInputs, SeedCorpusIsRead) {
  int n = 0;
  for (const auto& [name, target] : targets())
    for (const auto& p : inputs("corpus", name)) {
      EXPECT_NO_THROW(target(read_bytes(p))) << p;
      ++n;
    }
  EXPECT_GE(n, 17);  // the corpus is there (7 scenarios, 5 calibrations, 3 PFM, 2 CSV, 3 images)
}

TEST(FuzzInputs, EveryKeptCrashIsAnError) {
  for (const auto& [name, target] : targets())
    for (const auto& p : inputs("regressions", name))
      EXPECT_THROW(target(read_bytes(p)), Error) << p;
}

}  // namespace
}  // namespace visnav::fuzz

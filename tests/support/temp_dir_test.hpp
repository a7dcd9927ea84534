#pragma once
// A test fixture with a fresh folder per test, named after a prefix, the process and the test (so
// that parallel ctest processes never share one), removed afterwards.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace visnav::test {

class TempDirTest : public ::testing::Test {
 protected:
  /// `create`: make the folder in SetUp (false: only its path, for code that must create it).
  explicit TempDirTest(std::string prefix, bool create = true)
      : prefix_(std::move(prefix)), create_(create) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    if (create_) std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
  bool create_;
};

}  // namespace visnav::test

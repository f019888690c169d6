#pragma once
// Shared helpers of the tests: scratch folders and small fixtures.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include <random>
#include <string>

namespace anthesis::test {

/// A fresh folder under the system temp folder, removed when the object dies.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("anthesis-") + (info ? info->test_suite_name() + std::string("-") + info->name() : "t");
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The shared real-data folder beside the repository, or "" when absent (a user's clone).
inline std::string shared_data() {
#ifdef ANTHESIS_SHARED_DATA
  if (std::filesystem::is_directory(ANTHESIS_SHARED_DATA)) return ANTHESIS_SHARED_DATA;
#endif
  return "";
}

}  // namespace anthesis::test

#pragma once
// Shared helpers of the tests: scratch folders and small fixtures.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

namespace anthesis::test {

/// The sanitizer build (ANTHESIS_SANITIZED) runs a test's loop over fewer cases: the checks it
/// adds need each code path once, and its test code runs unoptimised.
#if defined(ANTHESIS_SANITIZED)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
/// `full` cases in the Release build, `sanitized` under the sanitizers.
constexpr int cases(int full, int sanitized) { return kSanitized ? sanitized : full; }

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

/// One run of the anthesis tool.
struct CliRun {
  int status;
  std::string out;       ///< stdout and stderr together
  double seconds = 0;    ///< wall time
};

#ifdef ANTHESIS_BIN
/// Runs `anthesis ARGS` through the shell and collects its output and exit status.
inline CliRun run_cli(const std::string& args) {
  const std::string cmd = std::string(ANTHESIS_BIN) + " " + args + " 2>&1";
  CliRun r{0, ""};
  const auto start = std::chrono::steady_clock::now();
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int s = pclose(p);
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}
#endif

/// The largest resident set of any finished child process of this one (and theirs), bytes.
inline double children_max_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

/// The shared real-data folder beside the repository, or "" when absent (a user's clone).
inline std::string shared_data() {
#ifdef ANTHESIS_SHARED_DATA
  if (std::filesystem::is_directory(ANTHESIS_SHARED_DATA)) return ANTHESIS_SHARED_DATA;
#endif
  return "";
}

}  // namespace anthesis::test

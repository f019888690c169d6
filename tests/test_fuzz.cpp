// The fuzz targets in every build: each reader accepts what Anthesis's writers write, survives
// a fixed set of mutations of it (cut short, bytes flipped, numbers blown up) with its own
// error at most, and replays the regression corpus (fuzz/corpus/TARGET: inputs that once
// crashed, hung or allocated without bound) the same way.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "core/random.h"
#include "fuzz/targets.h"

namespace anthesis::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<uint8_t>> mutations(const std::vector<uint8_t>& seed, uint64_t salt) {
  std::vector<std::vector<uint8_t>> out;
  for (size_t k = 0; k < 16; ++k) out.emplace_back(seed.begin(), seed.begin() + static_cast<std::ptrdiff_t>(seed.size() * k / 16));
  core::Random r(salt);
  for (int k = 0; k < 32; ++k) {
    std::vector<uint8_t> m = seed;
    const int flips = 1 + static_cast<int>(r.uniform(0, 4));
    for (int f = 0; f < flips && !m.empty(); ++f)
      m[static_cast<size_t>(r.uniform(0, static_cast<double>(m.size()) - 1e-9))] = static_cast<uint8_t>(r.uniform(0, 255.99));
    out.push_back(std::move(m));
  }
  // Every run of digits in turn made huge or negative: sizes and counts a header claims.
  const std::string text(seed.begin(), seed.end());
  int done = 0;
  for (size_t i = 0; i < text.size() && done < 24; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i])) || (i > 0 && std::isdigit(static_cast<unsigned char>(text[i - 1])))) continue;
    size_t j = i;
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
    for (const char* big : {"99999999999", "-1"}) {
      const std::string m = text.substr(0, i) + big + text.substr(j);
      out.emplace_back(m.begin(), m.end());
    }
    ++done;
  }
  return out;
}

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Fuzz, EveryTargetIsDistinctAndHasSeeds) {
  std::set<std::string> names;
  for (const Target& t : targets()) {
    EXPECT_TRUE(names.insert(t.name).second) << t.name;
    EXPECT_EQ(find_target(t.name), &t);
    EXPECT_FALSE(seeds(t).empty()) << t.name;
  }
  EXPECT_EQ(names.size(), 20u);
  EXPECT_EQ(find_target("no such"), nullptr);
}

class FuzzTarget : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzTarget, AcceptsItsSeedsAndSurvivesTheirMutations) {
  const Target& t = *find_target(GetParam());
  size_t refused = 0, runs = 0;
  uint64_t salt = 1;
  for (const auto& [name, seed] : seeds(t)) {
    std::string message;
    EXPECT_TRUE(accepts(t, seed, &message)) << t.name << " seed " << name << ": " << message;
    for (const std::vector<uint8_t>& m : mutations(seed, salt++)) {
      ++runs;
      message.clear();
      bool accepted = false;
      try {
        accepted = accepts(t, m, &message);
      } catch (const std::exception& e) {
        // Kept where ctest runs, to replay and to add to fuzz/corpus/TARGET with the fix.
        const std::string kept = std::string("fuzz-failure-") + t.name + "-" + std::to_string(runs) + t.extension;
        std::ofstream(kept, std::ios::binary).write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(m.size()));
        ADD_FAILURE() << t.name << ": mutation " << runs << " of seed " << name << " raised " << e.what() << " (input kept in " << kept << ")";
        continue;
      }
      if (!accepted) {
        ++refused;
        EXPECT_FALSE(message.empty()) << t.name << ": an error without a message";
      }
    }
  }
  // The empty input (the first cut) is refused by every reader.
  EXPECT_GE(refused, 1u) << t.name;
  EXPECT_GE(runs, 48u);
}

TEST_P(FuzzTarget, ReplaysTheRegressionCorpus) {
  const Target& t = *find_target(GetParam());
  const fs::path dir = fs::path(ANTHESIS_SOURCE_DIR) / "fuzz" / "corpus" / t.name;
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no regression inputs for " << t.name << " yet";
  size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    // Each is a malformed file that once crashed, hung or allocated without bound: now refused
    // by name.
    std::string message;
    EXPECT_FALSE(accepts(t, read_bytes(entry.path()), &message)) << entry.path();
    EXPECT_FALSE(message.empty()) << entry.path();
    ++n;
  }
  EXPECT_GT(n, 0u);
}

std::vector<std::string> target_names() {
  std::vector<std::string> out;
  for (const Target& t : targets()) out.push_back(t.name);
  return out;
}

std::string target_test_name(const ::testing::TestParamInfo<std::string>& param) { return param.param; }

INSTANTIATE_TEST_SUITE_P(Readers, FuzzTarget, ::testing::ValuesIn(target_names()), target_test_name);

}  // namespace
}  // namespace anthesis::fuzz

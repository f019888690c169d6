// anthesis_fuzz_seeds FOLDER [TARGET...]: writes each target's seeds into FOLDER/TARGET/.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "fuzz/targets.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: anthesis_fuzz_seeds FOLDER [TARGET...]\n");
    return 2;
  }
  const std::filesystem::path root = argv[1];
  for (const anthesis::fuzz::Target& t : anthesis::fuzz::targets()) {
    bool wanted = argc == 2;
    for (int a = 2; a < argc; ++a) wanted = wanted || std::string(argv[a]) == t.name;
    if (!wanted) continue;
    std::filesystem::create_directories(root / t.name);
    for (const auto& [name, bytes] : anthesis::fuzz::seeds(t)) {
      std::ofstream out(root / t.name / name, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      if (!out) {
        std::fprintf(stderr, "anthesis_fuzz_seeds: cannot write %s\n", (root / t.name / name).c_str());
        return 1;
      }
    }
  }
  return 0;
}

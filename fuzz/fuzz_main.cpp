// The libFuzzer driver of every target: one binary, run under the name fuzz_TARGET (a link to
// it), so the sanitizer build links one driver instead of one a target.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/targets.h"

namespace {
const anthesis::fuzz::Target* chosen = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  std::string name = *argc > 0 ? (*argv)[0] : "";
  name = name.substr(name.find_last_of('/') + 1);
  if (name.rfind("fuzz_", 0) == 0) name = name.substr(5);
  chosen = anthesis::fuzz::find_target(name);
  if (!chosen) {
    std::fprintf(stderr, "no fuzz target '%s': run this program as fuzz_TARGET (the links beside it)\n", name.c_str());
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // An exception other than Anthesis's own escapes and stops the run: libFuzzer reports it as
  // a crash with the input that raised it.
  (void)anthesis::fuzz::accepts(*chosen, {data, size});
  return 0;
}

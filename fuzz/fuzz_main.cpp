// A libFuzzer driver for one target, named by ANTHESIS_FUZZ_TARGET at compile time.
#include <cstdio>
#include <cstdlib>

#include "fuzz/targets.h"

namespace {
const anthesis::fuzz::Target& target() {
  static const anthesis::fuzz::Target* t = anthesis::fuzz::find_target(ANTHESIS_FUZZ_TARGET);
  if (!t) {
    std::fprintf(stderr, "no fuzz target %s\n", ANTHESIS_FUZZ_TARGET);
    std::abort();
  }
  return *t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // An exception other than Anthesis's own escapes and stops the run: libFuzzer reports it as
  // a crash with the input that raised it.
  (void)anthesis::fuzz::accepts(target(), {data, size});
  return 0;
}

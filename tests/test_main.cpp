// Test entry point: floating-point traps on in debug builds (as libigl does), so a NaN or a
// division by zero in the code under test fails loudly.
#include <gtest/gtest.h>

#if !defined(NDEBUG) && defined(__GLIBC__)
#include <fenv.h>
#endif

int main(int argc, char** argv) {
#if !defined(NDEBUG) && defined(__GLIBC__)
  feenableexcept(FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW);
#endif
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

// A test that fails on purpose, registered WILL_FAIL: if a failing expectation did not make the
// ELF exit non-zero, QEMU would report success and this CTest entry would turn red.
#include "plantar_test.hpp"

PT_TEST(DeliberateFailure, OneIsNotTwo) {
  PT_EXPECT_EQ(1, 2);
}

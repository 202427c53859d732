// The test binary's main: GoogleTest, then a leak check of the process when no test in it opened a
// Vulkan device (see deviceOpened in test_support.h). ctest runs one test per process, so every
// CPU-side test is leak-checked in the same ASan run that runs the GPU tests without one. The asan
// preset sets LSAN_OPTIONS=leak_check_at_exit=0, so the check here is the only one.
#include <cstdio>

#include <gtest/gtest.h>

#include "test_support.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

int main(int argc, char** argv) {
    testing::InitGoogleTest(&argc, argv);
    int rc = RUN_ALL_TESTS();
#if defined(__SANITIZE_ADDRESS__)
    if (!dao::test::deviceOpened() && __lsan_do_recoverable_leak_check() != 0) {
        std::fprintf(stderr, "error: LeakSanitizer found leaks (reported above)\n");
        rc = 1;
    }
#endif
    return rc;
}

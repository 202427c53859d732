// The test binary's main: GoogleTest, then a leak check of the process when no test in it opened a
// Vulkan device (see deviceOpened in test_support.h). ctest runs one test per process, so every
// CPU-side test is leak-checked in the same ASan run that runs the GPU tests without one. The asan
// preset sets LSAN_OPTIONS=leak_check_at_exit=0, so the check here is the only one.
#include <cstdio>

#include <gtest/gtest.h>

#include "test_support.h"

// ASan as GCC (__SANITIZE_ADDRESS__) and Clang (__has_feature) announce it; a sanitized build
// (DAO_SANITIZE, CMakeLists.txt) that this does not recognise fails to compile rather than skip
// the leak check.
#if defined(__SANITIZE_ADDRESS__)
#define DAO_TEST_LEAK_CHECK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DAO_TEST_LEAK_CHECK 1
#endif
#endif
#if defined(DAO_TEST_LEAK_CHECK)
#include <sanitizer/lsan_interface.h>
#elif defined(DAO_SANITIZED_BUILD)
#error "a sanitized build without a recognised AddressSanitizer: the leak check would be skipped"
#endif

int main(int argc, char** argv) {
    testing::InitGoogleTest(&argc, argv);
    int rc = RUN_ALL_TESTS();
#if defined(DAO_TEST_LEAK_CHECK)
    if (!dao::test::deviceOpened() && __lsan_do_recoverable_leak_check() != 0) {
        std::fprintf(stderr, "error: LeakSanitizer found leaks (reported above)\n");
        rc = 1;
    }
#endif
    return rc;
}

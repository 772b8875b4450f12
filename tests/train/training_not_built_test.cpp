// Without LibTorch, test_train still runs and says so: ctest lists the training tests as skipped, with the
// reason, instead of reporting nothing (the real tests are in training_test.cpp).
#ifndef GRCONV_HAVE_TRAINING
#include <gtest/gtest.h>

namespace grconv::train {
namespace {

TEST(Training, NotBuilt) { GTEST_SKIP() << "built without LibTorch (GRCONV_WITH_TRAINING=OFF)"; }

}  // namespace
}  // namespace grconv::train
#endif  // GRCONV_HAVE_TRAINING

// dds::NewerOnly, the gate grconv-controller puts in front of every grasp array and joint state it receives.
#include "drivers/dds/sample_order.hpp"

#include <gtest/gtest.h>

namespace grconv::dds {
namespace {

TEST(NewerOnly, AcceptsOnlyStrictlyNewerStampsAndCountsTheRest) {
  NewerOnly gate;
  EXPECT_TRUE(gate.newer(0));  // the first sample, whatever its stamp
  EXPECT_TRUE(gate.take(1000));
  EXPECT_FALSE(gate.take(1000));  // duplicate
  EXPECT_FALSE(gate.take(999));   // out of order
  EXPECT_TRUE(gate.take(1001));
  EXPECT_FALSE(gate.take(-5));
  EXPECT_EQ(gate.ignored(), 3u);
}

TEST(NewerOnly, ASampleRefusedLaterStillLetsTheNextOneThrough) {
  // newer() alone does not record: a sample that fails a later check (bad joint names) is not "used".
  NewerOnly gate;
  ASSERT_TRUE(gate.take(10));
  EXPECT_TRUE(gate.newer(20));
  EXPECT_TRUE(gate.newer(15));
  gate.accept(15);
  EXPECT_FALSE(gate.newer(15));
  EXPECT_TRUE(gate.newer(20));
  gate.count_ignored();
  EXPECT_EQ(gate.ignored(), 1u);
}

}  // namespace
}  // namespace grconv::dds

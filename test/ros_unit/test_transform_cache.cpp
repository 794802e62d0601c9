// The static-extrinsics cache (transform_cache.h): static chains answered from the cache until invalidate(),
// chains with a dynamic link and unknown frames looked up in the buffer every time.
#include <gtest/gtest.h>

#include "dkff_localization/ros/message_checks.h"
#include "dkff_localization/ros/transform_cache.h"

namespace dkff_localization {
namespace {

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child, double x,
                                          double stamp_s = 0.0) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.header.stamp.fromSec(stamp_s);
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.rotation.z = 0.6;  // a rotation about z, so that the direction of a lookup shows
  t.transform.rotation.w = 0.8;
  return t;
}

class TransformCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tf_.setTransform(transform("base_link", "camera", 1.5), "test", true);
    tf_.setTransform(transform("camera", "camera_optical", 0.1), "test", true);
  }
  /// The same lookup without the cache.
  core::Isometry3 direct(const std::string& target, const std::string& source, double stamp_s) {
    core::Isometry3 T;
    std::string error;
    EXPECT_TRUE(lookupTransform(tf_, target, source, ros::Time(stamp_s), T, &error)) << error;
    return T;
  }
  tf2::BufferCore tf_;
  StaticTransformCache cache_;
};

TEST_F(TransformCacheTest, AStaticChainIsLookedUpOnceUntilInvalidated) {
  core::Isometry3 T;
  std::string error;
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "camera_optical", ros::Time(10.0), T, &error)) << error;
  EXPECT_TRUE(T.isApprox(direct("base_link", "camera_optical", 10.0), 0.0));  // bit for bit
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "/camera_optical", ros::Time(11.0), T, &error));
  EXPECT_EQ(cache_.hits(), 1u);
  // Changed in the buffer without invalidate(): still the cached transform (what the owner must prevent).
  tf_.setTransform(transform("camera", "camera_optical", 0.7), "test", true);
  const core::Isometry3 before = T;
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "camera_optical", ros::Time(12.0), T, &error));
  EXPECT_TRUE(T.isApprox(before, 0.0));
  EXPECT_FALSE(T.isApprox(direct("base_link", "camera_optical", 12.0), 1e-12));
  cache_.invalidate();
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "camera_optical", ros::Time(12.0), T, &error));
  EXPECT_TRUE(T.isApprox(direct("base_link", "camera_optical", 12.0), 0.0));
  EXPECT_EQ(cache_.generation(), 1u);
  // The inverse direction is a pair of its own.
  ASSERT_TRUE(cache_.lookup(tf_, "camera_optical", "base_link", ros::Time(12.0), T, &error));
  EXPECT_TRUE(T.isApprox(direct("camera_optical", "base_link", 12.0), 0.0));
}

TEST_F(TransformCacheTest, AChainWithADynamicLinkIsLookedUpAtEachStamp) {
  tf_.setTransform(transform("odom", "base_link", 0.0, 1.0), "test", false);
  tf_.setTransform(transform("odom", "base_link", 2.0, 2.0), "test", false);
  core::Isometry3 T;
  std::string error;
  ASSERT_TRUE(cache_.lookup(tf_, "odom", "camera", ros::Time(1.5), T, &error)) << error;
  EXPECT_TRUE(T.isApprox(direct("odom", "camera", 1.5), 0.0));
  ASSERT_TRUE(cache_.lookup(tf_, "odom", "camera", ros::Time(2.0), T, &error)) << error;
  EXPECT_TRUE(T.isApprox(direct("odom", "camera", 2.0), 0.0));
  EXPECT_FALSE(cache_.lookup(tf_, "odom", "camera", ros::Time(3.0), T, &error));  // extrapolation, as tf2 says
  EXPECT_FALSE(error.empty());
  EXPECT_EQ(cache_.hits(), 0u);
}

TEST_F(TransformCacheTest, AnUnknownFrameIsRetriedAndCachedOnceItArrives) {
  core::Isometry3 T;
  std::string error;
  EXPECT_FALSE(cache_.lookup(tf_, "base_link", "lidar", ros::Time(1.0), T, &error));
  EXPECT_FALSE(error.empty());
  tf_.setTransform(transform("base_link", "lidar", 2.0), "test", true);
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "lidar", ros::Time(1.0), T, &error)) << error;
  EXPECT_DOUBLE_EQ(T.translation().x(), 2.0);
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "lidar", ros::Time(1.0), T, &error));
  EXPECT_EQ(cache_.hits(), 1u);
  ASSERT_TRUE(cache_.lookup(tf_, "base_link", "base_link", ros::Time(1.0), T, &error));
  EXPECT_TRUE(T.isApprox(core::Isometry3::Identity(), 0.0));
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

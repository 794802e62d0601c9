// Per-input time offsets in LocalizerCore (issue 8): a fixed `time_offset` restores the accuracy lost to a
// GPS latency and is published in ~local_filters; bad offset parameters are refused; the offsets are saved
// as a seeds file that the next run's parameters read back.
#include <gtest/gtest.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>

#include "dkff_localization/ros/localizer_core.h"
#include "dkff_localization/ros/time_offset_seeds.h"

namespace dkff_localization {
namespace {

constexpr double kLatencyS = 0.2;  // a fix stamped t describes the vehicle at t - 0.2 s

XmlRpc::XmlRpcValue input(const std::string& name, const std::string& type, const std::string& topic) {
  XmlRpc::XmlRpcValue v;
  v["name"] = name;
  v["type"] = type;
  v["topic"] = topic;
  return v;
}

/// Planar truth sampled on a fine grid: speed and yaw rate vary (turns) or not (straight).
struct Track {
  bool turns = false;  // the turning drive is not used yet (see docs/EVALUATION.md, "Sensor latency")
  double speed(double t) const { return turns ? 10.0 + 3.0 * std::sin(0.3 * t) : 10.0; }
  double yawRate(double t) const { return turns ? 0.25 * std::sin(0.2 * t) : 0.0; }
  std::vector<Eigen::Vector3d> poses;  // x, y, yaw every kStep from t = 0
  static constexpr double kStep = 1e-3;
  void build(double seconds) {
    poses.assign(1, Eigen::Vector3d::Zero());
    for (double t = 0.0; t < seconds + 1.0; t += kStep) {
      Eigen::Vector3d p = poses.back();
      const double yaw_mid = p.z() + 0.5 * kStep * yawRate(t);
      p.x() += kStep * speed(t + 0.5 * kStep) * std::cos(yaw_mid);
      p.y() += kStep * speed(t + 0.5 * kStep) * std::sin(yaw_mid);
      p.z() += kStep * yawRate(t + 0.5 * kStep);
      poses.push_back(p);
    }
  }
  Eigen::Vector3d at(double t) const {
    const auto i = static_cast<std::size_t>(std::lround(std::max(t, 0.0) / kStep));
    return poses.at(std::min(i, poses.size() - 1));
  }
};

class TimeOffsetCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tree_["model"] = "2d";
    tree_["gps_origin"]["projection"] = "local_cartesian";
    tree_["gps_origin"]["latitude"] = 49.0;
    tree_["gps_origin"]["longitude"] = 8.4;
    tree_["initialization"]["mode"] = "pose";
    tree_["inputs"].setSize(2);
    tree_["inputs"][0] = input("gps", "gps", "gps/fix");
    tree_["inputs"][0]["use_altitude"] = false;
    tree_["inputs"][1] = input("odom", "odometry", "wheel/odom");
    tf_ = std::make_shared<tf2::BufferCore>();
    geometry_msgs::TransformStamped m;
    m.header.frame_id = "base_link";
    m.child_frame_id = "gps";
    m.transform.rotation.w = 1.0;
    tf_->setTransform(m, "test", true);
  }

  /// Drives `seconds`; returns the RMS horizontal error [m] over the second half.
  double drive(const Track& track, double seconds) {
    core_ = std::make_unique<LocalizerCore>(loadLocalizerParams(tree_, nullptr), tf_);
    geometry_msgs::PoseWithCovarianceStamped p;
    p.header.frame_id = "map";
    p.pose.pose.orientation.w = 1.0;
    p.pose.covariance[0] = p.pose.covariance[7] = 4.0;
    p.pose.covariance[14] = p.pose.covariance[21] = p.pose.covariance[28] = 1e-2;
    p.pose.covariance[35] = 1e-3;
    p.header.stamp.fromSec(kT0);
    std::string problem;
    EXPECT_TRUE(core_->setPose(p, &problem)) << problem;
    GeographicLib::LocalCartesian lc(49.0, 8.4, 0.0);
    double sq = 0.0;
    int n = 0;
    for (int k = 1; k * 0.05 <= seconds + 1e-9; ++k) {
      const double t = k * 0.05;
      nav_msgs::Odometry o;
      o.header.stamp.fromSec(kT0 + t);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.twist.twist.linear.x = track.speed(t);
      o.twist.twist.angular.z = track.yawRate(t);
      o.twist.covariance[0] = o.twist.covariance[7] = 0.0025;
      o.twist.covariance[35] = 1e-4;
      core_->addOdometry(1, o, kT0 + t);
      if (k % 4 == 0) {
        const Eigen::Vector3d q = track.at(t - kLatencyS);
        sensor_msgs::NavSatFix f;
        f.header.stamp.fromSec(kT0 + t);
        f.header.frame_id = "gps";
        f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
        lc.Reverse(q.x(), q.y(), 0.0, f.latitude, f.longitude, f.altitude);
        f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
        f.position_covariance = {0.09, 0, 0, 0, 0.09, 0, 0, 0, 0.25};
        core_->addGps(0, f, kT0 + t);
      }
      core_->update(kT0 + t);
      if (t > 0.5 * seconds) {
        core::Vector x;
        core::Matrix P;
        EXPECT_TRUE(core_->estimate(kT0 + t, x, P));
        EXPECT_TRUE(x.allFinite() && P.allFinite());
        const Eigen::Vector3d truth = track.at(t);
        sq += std::pow(x(idx_.x) - truth.x(), 2) + std::pow(x(idx_.y) - truth.y(), 2);
        ++n;
      }
    }
    return std::sqrt(sq / std::max(n, 1));
  }

  static constexpr double kT0 = 1000.0;
  XmlRpc::XmlRpcValue tree_;
  std::shared_ptr<tf2::BufferCore> tf_;
  std::unique_ptr<LocalizerCore> core_;
  const core::StateIndex idx_ = core::StateIndex::filter2d();
};

TEST_F(TimeOffsetCoreTest, FixedOffsetByParameterRestoresTheAccuracy) {
  Track track;
  track.build(30.0);
  const double rmse_latent = drive(track, 30.0);
  tree_["inputs"][0]["time_offset"] = -kLatencyS;
  const double rmse_fixed = drive(track, 30.0);
  // 0.2 s at 10 m/s: the uncorrected estimate trails by about 2 m; corrected it is at the GPS noise level.
  EXPECT_GT(rmse_latent, 1.0);
  EXPECT_LT(rmse_fixed, 0.3);
  const LocalFilterStatusArray status = core_->filterStatus(ros::Time(kT0));
  ASSERT_EQ(status.filters.size(), 2u);
  EXPECT_DOUBLE_EQ(status.filters[0].time_offset, -kLatencyS);
  EXPECT_EQ(status.filters[0].time_offset_stddev, 0.0);
  EXPECT_EQ(status.filters[1].time_offset, 0.0);
}

TEST_F(TimeOffsetCoreTest, BadOffsetParametersAreRefused) {
  tree_["inputs"][0]["time_offset"] = 50.0;
  EXPECT_THROW(loadLocalizerParams(tree_, nullptr), ParameterError);
  tree_["inputs"][0]["time_offset"] = 0.0;
  tree_["inputs"][0]["time_offset_stddev"] = 0.2;
  tree_["inputs"][0]["time_offset_bound"] = 0.1;
  EXPECT_THROW(loadLocalizerParams(tree_, nullptr), ParameterError);
  tree_["inputs"][0]["time_offset_bound"] = 0.5;
  tree_["inputs"][0]["time_offset_process_noise"] = -1.0;
  EXPECT_THROW(loadLocalizerParams(tree_, nullptr), ParameterError);
  tree_["inputs"][0]["time_offset_process_noise"] = 1e-5;
  tree_["inputs"][0]["time_offset_observability"] = 1.0;  // a probability in [0, 1)
  EXPECT_THROW(loadLocalizerParams(tree_, nullptr), ParameterError);
  tree_["inputs"][0]["time_offset_observability"] = 0.0;  // 0: the offset column is always used
  const LocalizerParams p = loadLocalizerParams(tree_, nullptr);
  EXPECT_DOUBLE_EQ(p.inputs[0].time_offset_estimation.observability_probability, 0.0);
}

TEST_F(TimeOffsetCoreTest, SeedsReplaceTheTimeOffsetOfTheirInput) {
  tree_["inputs"][0]["time_offset"] = -0.3;
  tree_["time_offset_seeds"]["gps"] = -0.12;
  tree_["time_offset_seeds"]["odom"] = 0.01;
  tree_["time_offset_seeds"]["no_such_input"] = 1.0;
  std::vector<std::string> unused;
  const LocalizerParams p = loadLocalizerParams(tree_, &unused);
  EXPECT_DOUBLE_EQ(p.inputs[0].time_offset_s, -0.12);
  EXPECT_DOUBLE_EQ(p.inputs[1].time_offset_s, 0.01);
  EXPECT_NE(std::find(unused.begin(), unused.end(), "~time_offset_seeds.no_such_input"), unused.end());
  tree_["time_offset_seeds"]["gps"] = 50.0;
  EXPECT_THROW(loadLocalizerParams(tree_, nullptr), ParameterError);
  tree_["time_offset_seeds"]["gps"] = "soon";
  EXPECT_THROW(loadLocalizerParams(tree_, nullptr), ParameterError);
}

/// The seeds file's value of `name` (its line `  "name": value  # ...`); NaN when absent.
double seedIn(const std::string& yaml, const std::string& name, std::string* comment = nullptr) {
  const std::regex line("^  \"" + name + "\": ([-+0-9.eE]+)  # (.*)$");
  std::istringstream in(yaml);
  std::smatch m;
  for (std::string l; std::getline(in, l);) {
    if (std::regex_match(l, m, line)) {
      if (comment) *comment = m[2];
      return std::stod(m[1]);
    }
  }
  return std::nan("");
}

TEST_F(TimeOffsetCoreTest, SavedOffsetsSeedTheNextRun) {
  tree_["inputs"][0]["time_offset"] = -0.1;
  tree_["inputs"][0]["estimate_time_offset"] = true;
  tree_["inputs"][0]["time_offset_stddev"] = 0.05;
  tree_["inputs"][1]["time_offset"] = 0.02;
  Track track;
  track.build(20.0);
  drive(track, 20.0);
  double offset_s = 0.0, stddev_s = 0.0;
  core_->timeOffset(0, offset_s, stddev_s);
  ASSERT_TRUE(std::isfinite(offset_s));
  ASSERT_GT(std::abs(offset_s + 0.1), 1e-4);  // the estimate moved: the seed differs from time_offset
  EXPECT_GT(stddev_s, 0.0);

  const std::string path = ::testing::TempDir() + "/dkff_time_offsets.yaml";
  std::string error;
  ASSERT_TRUE(writeTimeOffsetSeeds(*core_, path, kT0 + 20.0, &error)) << error;
  std::ifstream f(path);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("time_offset_seeds:\n"), std::string::npos) << text;
  std::string comment;
  const double gps_seed = seedIn(text, "gps", &comment);
  EXPECT_NEAR(gps_seed, offset_s, 1e-5) << text;  // 6 significant digits
  EXPECT_NE(comment.find("estimated, stddev"), std::string::npos) << comment;
  EXPECT_NEAR(seedIn(text, "odom", &comment), 0.02, 1e-12);
  EXPECT_EQ(comment, "fixed");

  // The next run, configured as before plus the saved file: the gps input starts at the saved offset.
  tree_["time_offset_seeds"]["gps"] = gps_seed;
  tree_["time_offset_seeds"]["odom"] = seedIn(text, "odom");
  const LocalizerCore next(loadLocalizerParams(tree_, nullptr), tf_);
  double next_offset_s = 0.0, next_stddev_s = 0.0;
  next.timeOffset(0, next_offset_s, next_stddev_s);
  EXPECT_DOUBLE_EQ(next_offset_s, gps_seed);  // before initialization: time_offset + the prior mean 0
  EXPECT_DOUBLE_EQ(next_stddev_s, 0.05);
  std::remove(path.c_str());
}

TEST_F(TimeOffsetCoreTest, UnwritableSeedsFileIsAnErrorNotACrash) {
  core_ = std::make_unique<LocalizerCore>(loadLocalizerParams(tree_, nullptr), tf_);
  std::string error;
  EXPECT_FALSE(writeTimeOffsetSeeds(*core_, "/nonexistent_dir/offsets.yaml", 0.0, &error));
  EXPECT_NE(error.find("/nonexistent_dir/offsets.yaml"), std::string::npos) << error;
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

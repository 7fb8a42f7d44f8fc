// geometry.h and observation.h's goal geometry / state normalisation: the sign conventions and
// limits that every observation, reward and planner relies on; and the ObservationBuilder that
// assembles the policy's inputs from them (simulator and nodelets alike).
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/observation.h"

namespace uav_fusion_nav {
namespace {

using testing::box;
using testing::cylinder;
constexpr double kPi = 3.14159265358979323846;

TEST(Geometry, CylinderSignedDistanceIsNegativeInside) {
  const Obstacle c = cylinder(1.0, 2.0, 0.5);
  EXPECT_NEAR(c.signedDistance(4.0, 6.0), 5.0 - 0.5, 1e-12);  // 3-4-5 from the centre
  EXPECT_NEAR(c.signedDistance(1.2, 2.0), -0.3, 1e-12);
  EXPECT_NEAR(c.signedDistance(1.0, 2.0), -0.5, 1e-12);
  EXPECT_NEAR(c.boundingRadius(), 0.5, 1e-12);
}

TEST(Geometry, RotatedBoxSignedDistanceFollowsItsYaw) {
  // 4 m x 1 m box turned by 90 deg: long along world y.
  const Obstacle b = box(0.0, 0.0, 4.0, 1.0, 0.5 * kPi);
  EXPECT_NEAR(b.signedDistance(0.0, 3.0), 1.0, 1e-9);  // beyond its end (half length 2)
  EXPECT_NEAR(b.signedDistance(2.0, 0.0), 1.5, 1e-9);  // beside it (half width 0.5)
  EXPECT_NEAR(b.signedDistance(1.5, 3.0), std::hypot(1.0, 1.0), 1e-9);  // off a corner
  EXPECT_NEAR(b.signedDistance(0.0, 1.8), -0.2, 1e-9);  // inside, 0.2 m from the end face
  EXPECT_NEAR(b.boundingRadius(), 0.5 * std::hypot(4.0, 1.0), 1e-12);
}

TEST(Geometry, RayEntersAndLeavesTheFootprint) {
  const Obstacle c = cylinder(5.0, 0.0, 1.0);
  double t_in = 0, t_out = 0;
  ASSERT_TRUE(intersectFootprint(c, 0, 0, 1, 0, &t_in, &t_out));
  EXPECT_NEAR(t_in, 4.0, 1e-12);
  EXPECT_NEAR(t_out, 6.0, 1e-12);
  EXPECT_FALSE(intersectFootprint(c, 0, 1.01, 1, 0, &t_in, &t_out));  // passes just beside it
  ASSERT_TRUE(intersectFootprint(c, 5.0, 0.0, 0, 1, &t_in, &t_out));  // from inside
  EXPECT_LT(t_in, 0.0);
  EXPECT_NEAR(t_out, 1.0, 1e-12);
  const Obstacle b = box(0.0, 3.0, 2.0, 2.0, 0.25 * kPi);  // a diamond: corner at y = 3 - sqrt 2
  ASSERT_TRUE(intersectFootprint(b, 0, 0, 0, 1, &t_in, &t_out));
  EXPECT_NEAR(t_in, 3.0 - std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(t_out, 3.0 + std::sqrt(2.0), 1e-9);
  EXPECT_FALSE(intersectFootprint(b, 0, 0, 0, -1, &t_in, &t_out));  // behind the origin
}

TEST(Geometry, WrapAngleMapsToMinusPiToPi) {
  EXPECT_NEAR(wrapAngle(kPi), -kPi, 1e-12);  // half-open: +pi becomes -pi
  EXPECT_NEAR(wrapAngle(-kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(7.0 * kPi + 0.1), -kPi + 0.1, 1e-9);
  EXPECT_NEAR(wrapAngle(0.3), 0.3, 1e-15);
}

TEST(Observation, GoalBearingIsPositiveToTheLeft) {
  double d = 0, th = 0;
  goalGeometry(1.0, 1.0, 0.0, 1.0, 4.0, &d, &th);  // facing +x, goal straight to +y
  EXPECT_NEAR(d, 3.0, 1e-12);
  EXPECT_NEAR(th, 0.5 * kPi, 1e-12);
  goalGeometry(0.0, 0.0, 0.5 * kPi, 2.0, 0.0, &d, &th);  // facing +y, goal at +x: to the right
  EXPECT_NEAR(th, -0.5 * kPi, 1e-12);
  goalGeometry(0.0, 0.0, 3.0, -1.0, -0.2, &d, &th);  // across the +-pi seam: wrapped
  EXPECT_NEAR(th, wrapAngle(std::atan2(-0.2, -1.0) - 3.0), 1e-12);
  EXPECT_LT(std::abs(th), 0.5);
}

TEST(Observation, StateIsNormalisedToTheUnitIntervalAndClamped) {
  const StateNormalization n;  // 30 m, 1 m/s, 1 rad/s
  float s[kMotionStateSize];
  normalizeState(n, 15.0, 0.5 * kPi, -1.0, 0.5, s);
  EXPECT_FLOAT_EQ(s[0], 0.5f);    // d / 30
  EXPECT_FLOAT_EQ(s[1], 1.0f);    // (sin + 1) / 2: goal to the left
  EXPECT_NEAR(s[2], 0.5f, 1e-7);  // (cos + 1) / 2
  EXPECT_FLOAT_EQ(s[3], 0.0f);    // v = -v_max
  EXPECT_FLOAT_EQ(s[4], 0.75f);
  normalizeState(n, 45.0, -0.5 * kPi, 2.0, -3.0, s);
  EXPECT_FLOAT_EQ(s[0], 1.0f);  // beyond the range: clamped
  EXPECT_FLOAT_EQ(s[1], 0.0f);
  EXPECT_FLOAT_EQ(s[3], 1.0f);
  EXPECT_FLOAT_EQ(s[4], 0.0f);
}

// One point per bin centre along the horizontal ring, at the given ranges (level, body frame).
std::vector<float> ringXyz(const LidarDownsamplerConfig& c, const std::vector<float>& range_m) {
  std::vector<float> xyz;
  const double width = 2.0 * kPi / c.num_bins;
  for (int i = 0; i < c.num_bins; ++i) {
    const double a = c.angle_min_rad + (i + 0.5) * width;
    xyz.insert(xyz.end(), {static_cast<float>(range_m[i] * std::cos(a)),
                           static_cast<float>(range_m[i] * std::sin(a)), 0.f});
  }
  return xyz;
}

ObservationBuilder smallBuilder(LidarDownsamplerConfig* lidar_out = nullptr, int frames = 1) {
  LidarDownsamplerConfig lidar;
  lidar.num_bins = 8;
  lidar.voxel_leaf_m = 0.0;
  DepthPreprocessorConfig depth;
  depth.out_width = 8;
  depth.out_height = 8;
  depth.frames = 3;
  if (lidar_out) *lidar_out = lidar;
  return ObservationBuilder(lidar, depth, StateNormalization{}, frames);
}

TEST(ObservationBuilder, LidarBinsAreNormalisedRangesAndMinRangeIsInMetres) {
  LidarDownsamplerConfig c;
  ObservationBuilder b = smallBuilder(&c);
  ASSERT_EQ(b.lidarSize(), 8);
  std::vector<float> r = {2.0f, 9.0f, 4.0f, 20.0f, 0.05f, 1.5f, 5.0f, 7.0f};
  const std::vector<float> xyz = ringXyz(c, r);
  b.setLidarXyz(xyz.data(), xyz.size() / 3);
  // beyond max_range (20 m) and inside min_range (0.05 m, a self-hit) read the max range: 10 m
  const std::vector<float> want_m = {2.0f, 9.0f, 4.0f, 10.0f, 10.0f, 1.5f, 5.0f, 7.0f};
  float lidar[8];
  b.write(nullptr, lidar, nullptr);
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(b.binsM()[i], want_m[i], 1e-5) << "bin " << i;
    EXPECT_NEAR(lidar[i], want_m[i] / 10.0f, 1e-6) << "bin " << i;
  }
  EXPECT_NEAR(b.minRange(), 1.5f, 1e-5);
  // a new scan replaces the old one entirely (no stale bin survives)
  std::vector<float> far(8, 8.0f);
  const std::vector<float> xyz2 = ringXyz(c, far);
  b.setLidarXyz(xyz2.data(), xyz2.size() / 3);
  b.write(nullptr, lidar, nullptr);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(lidar[i], 0.8f, 1e-6) << "bin " << i;
  EXPECT_NEAR(b.minRange(), 8.0f, 1e-5);
}

TEST(ObservationBuilder, StateIsTheNormalisedVector) {
  ObservationBuilder b = smallBuilder();
  b.setState(15.0, 0.5 * kPi, -1.0, 0.5, 3.0, -2.0, 1.0);
  ASSERT_EQ(b.stateSize(), kMotionStateSize);  // no track lags: the paper's 5-vector
  float want[kMotionStateSize], got[kMotionStateSize] = {-1, -1, -1, -1, -1};
  normalizeState(StateNormalization{}, 15.0, 0.5 * kPi, -1.0, 0.5, want);
  b.write(nullptr, nullptr, got);  // no depth, no LiDAR asked for: only the state written
  for (int i = 0; i < kMotionStateSize; ++i) EXPECT_FLOAT_EQ(got[i], want[i]) << "state " << i;
}

/// Track memory: lag k is where the UAV was k decisions ago, in the current body frame (forward,
/// left), scaled by k x track_step_m to [0, 1]; before k decisions, the episode's first position.
TEST(StateVector, TrackIsPastPositionsInTheBodyFrame) {
  StateNormalization n;
  n.track_lags = {1, 2};
  n.track_step_m = 1.0;
  StateVector v(n);
  ASSERT_EQ(v.size(), 9);
  auto track = [&](int i) { return v.data()[kMotionStateSize + i]; };
  v.set(10.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(track(i), 0.5f) << i;  // no past: here
  v.set(10.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0);
  EXPECT_FLOAT_EQ(track(0), 0.0f);  // lag 1: 1 m behind, scale 1 m -> (-1 + 1) / 2
  EXPECT_FLOAT_EQ(track(1), 0.5f);
  EXPECT_FLOAT_EQ(track(2), 0.25f);  // lag 2 (the first position): 1 m behind, scale 2 m
  EXPECT_FLOAT_EQ(track(3), 0.5f);
  v.set(10.0, 0.0, 0.5, 0.0, 1.0, 1.0, 0.5 * kPi);  // turned left, flew 1 m along +y
  EXPECT_NEAR(track(0), 0.0f, 1e-6);                // (1, 0) is 1 m behind
  EXPECT_NEAR(track(1), 0.5f, 1e-6);
  EXPECT_NEAR(track(2), 0.25f, 1e-6);  // (0, 0): 1 m behind and 1 m to the right, scale 2 m
  EXPECT_NEAR(track(3), 0.75f, 1e-6) << "left is +y of the body: the origin lies to the right";
  // the motion part is normalizeState's
  float want[kMotionStateSize];
  normalizeState(n, 10.0, 0.0, 0.5, 0.0, want);
  for (int i = 0; i < kMotionStateSize; ++i) EXPECT_FLOAT_EQ(v.data()[i], want[i]) << i;
  // a new episode forgets the track
  v.reset();
  v.set(10.0, 0.0, 0.5, 0.0, 7.0, -3.0, 1.0);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(track(i), 0.5f) << i;
  // far away is clamped
  v.set(10.0, 0.0, 0.5, 0.0, 107.0, -3.0, 0.0);
  EXPECT_FLOAT_EQ(track(0), 0.0f);
}

TEST(StateVector, LongestLagReadsTheRingsOldestSlot) {
  StateNormalization n;
  n.track_lags = {kMaxTrackLag};
  n.track_step_m = 1.0;
  StateVector v(n);
  for (int t = 0; t <= 3 * kMaxTrackLag; ++t) {  // along +x at 0.5 m per decision
    v.set(10.0, 0.0, 0.5, 0.0, 0.5 * t, 0.0, 0.0);
    const double behind = 0.5 * std::min(t, kMaxTrackLag);
    ASSERT_NEAR(v.data()[kMotionStateSize], 0.5 * (1.0 - behind / kMaxTrackLag), 1e-6) << t;
  }
}

TEST(StateVector, InvalidTrackLagsAreNamed) {
  for (const std::vector<int>& lags : std::vector<std::vector<int>>{
           {0}, {4, 2}, {3, 3}, {kMaxTrackLag + 1}, {1, 2, 3, 4, 5, 6, 7, 8, 9}}) {
    StateNormalization n;
    n.track_lags = lags;
    try {
      StateVector v(n);
      FAIL() << "accepted " << lags.size() << " lags starting " << lags[0];
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "observation.track_lags") << e.what();
    }
  }
  EXPECT_EQ(
      parseSimConfig(YAML::Load("observation: {track_lags: [2, 4, 8, 16]}"), "<t>").stateSize(),
      13);
  try {
    parseSimConfig(YAML::Load("observation: {track_lags: [8, 4]}"), "<t>");
    FAIL() << "parsed decreasing lags";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "observation.track_lags") << e.what();
  }
  EXPECT_TRUE(SimConfig{}.track_lags.empty());  // the default: the paper's 5-vector
}

TEST(ObservationBuilder, DepthStackIsOldestFirstAndResetRefillsFromTheNextFrame) {
  ObservationBuilder b = smallBuilder();
  constexpr int kPixels = 8 * 8;
  ASSERT_EQ(b.depthSize(), 3u * kPixels);
  std::vector<float> stack(b.depthSize());
  auto frame = [](float metres) { return cv::Mat(8, 8, CV_32FC1, cv::Scalar(metres)); };
  b.pushDepth(frame(1.0f));  // first frame after construction fills the whole stack
  b.write(stack.data(), nullptr, nullptr);
  for (float x : stack) EXPECT_NEAR(x, 0.1f, 1e-6);
  b.pushDepth(frame(2.0f));
  b.pushDepth(frame(3.0f));
  b.write(stack.data(), nullptr, nullptr);
  for (int f = 0; f < 3; ++f)  // oldest first: 1, 2, 3 m
    for (int k = 0; k < kPixels; ++k)
      EXPECT_NEAR(stack[f * kPixels + k], 0.1f * (f + 1), 1e-6) << f;
  b.reset();  // a new episode: the next frame fills the stack again, no frame of the old one left
  b.pushDepth(frame(5.0f));
  b.write(stack.data(), nullptr, nullptr);
  for (float x : stack) EXPECT_NEAR(x, 0.5f, 1e-6);
}

TEST(ObservationBuilder, InvalidNormalisationIsRefusedNamingTheField) {
  StateNormalization n;
  n.distance_max_m = 0.0;
  try {
    ObservationBuilder(LidarDownsamplerConfig{}, DepthPreprocessorConfig{}, n);
    FAIL() << "accepted distance_max_m = 0";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("observation.distance_max_m"), std::string::npos)
        << e.what();
  }
}

/// Pushes a scan whose 8 bins all read `metres` (bin i: metres + 0.1 i, so frames and bins differ).
void pushScan(ObservationBuilder& b, const LidarDownsamplerConfig& c, float metres) {
  std::vector<float> r(8);
  for (int i = 0; i < 8; ++i) r[i] = metres + 0.1f * i;
  const std::vector<float> xyz = ringXyz(c, r);
  b.setLidarXyz(xyz.data(), xyz.size() / 3);
}

TEST(ObservationBuilder, LidarHistoryIsOldestFirstAndTheFirstScanAfterResetFillsIt) {
  LidarDownsamplerConfig c;
  ObservationBuilder b = smallBuilder(&c, 3);
  ASSERT_EQ(b.lidarSize(), 3 * 8);
  ASSERT_EQ(b.lidarFrames(), 3);
  std::vector<float> lidar(24, -1.f);
  // frame f of the written observation holds the scan of `metres[f]`
  auto expectFrames = [&](const std::vector<float>& metres, const char* when) {
    b.write(nullptr, lidar.data(), nullptr);
    for (int f = 0; f < 3; ++f)
      for (int i = 0; i < 8; ++i)
        EXPECT_NEAR(lidar[f * 8 + i], (metres[f] + 0.1f * i) / 10.f, 1e-6)
            << when << ": frame " << f << " bin " << i;
  };
  pushScan(b, c, 1.f);  // the first scan stands in for the two before it
  expectFrames({1.f, 1.f, 1.f}, "decision 1");
  pushScan(b, c, 2.f);
  expectFrames({1.f, 1.f, 2.f}, "decision 2");
  pushScan(b, c, 3.f);
  expectFrames({1.f, 2.f, 3.f}, "decision 3");
  pushScan(b, c, 4.f);  // the ring wraps: the oldest (1 m) is dropped
  expectFrames({2.f, 3.f, 4.f}, "decision 4");
  // the reward's d_o and the planners read the newest scan only
  EXPECT_NEAR(b.minRange(), 4.f, 1e-5);
  EXPECT_NEAR(b.binsM()[7], 4.7f, 1e-5);
  b.reset();  // a new episode: nothing of the old one survives, the next scan fills all three
  pushScan(b, c, 5.f);
  expectFrames({5.f, 5.f, 5.f}, "after reset");
  pushScan(b, c, 6.f);
  expectFrames({5.f, 5.f, 6.f}, "after reset + 1");
}

TEST(ObservationBuilder, InvalidLidarFramesAreRefusedNamingTheField) {
  for (int frames : {0, -1, kMaxLidarFrames + 1}) {
    try {
      ObservationBuilder(LidarDownsamplerConfig{}, DepthPreprocessorConfig{}, StateNormalization{},
                         frames);
      FAIL() << "accepted lidar_frames = " << frames;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "observation.lidar_frames") << e.what();
    }
    SimConfig sim;
    sim.lidar_frames = frames;
    try {
      sim.validate();
      FAIL() << "SimConfig accepted lidar_frames = " << frames;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "observation.lidar_frames") << e.what();
    }
  }
  // the YAML parser reads the key and refuses a bad value naming it (and the source)
  EXPECT_EQ(parseSimConfig(YAML::Load("observation: {lidar_frames: 16}"), "<t>").lidarSize(),
            16 * 128);
  try {
    parseSimConfig(YAML::Load("observation: {lidar_frames: 17}"), "<t>");
    FAIL() << "parsed lidar_frames = 17";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "observation.lidar_frames") << e.what();
    EXPECT_NE(std::string(e.what()).find("<t>"), std::string::npos) << e.what();
  }
  EXPECT_EQ(SimConfig{}.lidar_frames, 1);  // the default: today's observation
}

}  // namespace
}  // namespace uav_fusion_nav

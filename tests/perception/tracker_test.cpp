#include "pointguard/perception/tracker.h"

#include <gtest/gtest.h>

#include <random>

namespace pointguard::perception {
namespace {

constexpr std::int64_t kFrameNs = 100'000'000;  // 10 Hz

datasets::TargetsDescription TwoTargets() {
  datasets::TargetsDescription targets;
  targets.tag_size_m = 0.08;
  targets.targets = {{0, datasets::Hand::kRight}, {1, datasets::Hand::kLeft}};
  return targets;
}

TagSighting Sighting(int id, const Eigen::Vector3d& p_BT, double sigma_m = 0.001) {
  TagSighting s;
  s.id = id;
  s.status = SightingStatus::kTriangulated;
  s.seen = {true, true};
  s.p_BT = p_BT;
  s.X_BT.translation() = p_BT;
  s.covariance_p_BT = sigma_m * sigma_m * Eigen::Matrix3d::Identity();
  return s;
}

TEST(Tracker, ConstantVelocityTargetIsPredictedToTheControllerTick) {
  Tracker tracker(TwoTargets());
  const Eigen::Vector3d p0(0.8, -0.2, 1.0), v(0.3, 0.1, -0.2);
  for (int k = 0; k < 30; ++k) {
    const std::int64_t t = k * kFrameNs;
    const TagSighting s = Sighting(0, p0 + v * (t * 1e-9));
    ASSERT_EQ(tracker.Update(t, std::span(&s, 1)), UpdateStatus::kOk);
  }
  // 35 ms after the last frame, as a 200 Hz controller would ask.
  const std::int64_t t_query = 29 * kFrameNs + 35'000'000;
  const TrackedTarget target = tracker.Predict(0, t_query);
  EXPECT_EQ(target.state, TrackState::kTracking);
  EXPECT_TRUE(target.visible);
  EXPECT_NEAR(target.age_s, 0.035, 1e-12);
  EXPECT_EQ(target.stamp_ns, t_query);
  EXPECT_LT((target.p_BT - (p0 + v * (t_query * 1e-9))).norm(), 5e-4)
      << "the prediction must extrapolate with the estimated velocity";
  EXPECT_LT((target.v_BT - v).norm(), 0.02);
  EXPECT_EQ(target.hand, datasets::Hand::kRight);
}

// The position variance of the optimal constant-velocity filter of one axis after n sightings
// of variance r, 1/rate apart, with white-acceleration PSD q: the Riccati recursion written
// out by hand (a differential check of the tracker's 6-state filter).
double RiccatiPositionVariance(double q, double r, double dt, double v0_var, int n) {
  double ppp = r, ppv = 0, pvv = v0_var;  // after the first sighting
  for (int k = 1; k < n; ++k) {
    // Predict.
    ppp += 2 * dt * ppv + dt * dt * pvv + q * dt * dt * dt / 3;
    ppv += dt * pvv + q * dt * dt / 2;
    pvv += q * dt;
    // Update with a position measurement.
    const double s = ppp + r, kp = ppp / s, kv = ppv / s;
    pvv -= kv * ppv;
    ppv -= kp * ppv;
    ppp -= kp * ppp;
  }
  return ppp;
}

TEST(Tracker, NoisySightingsAreSmoothedWhenTheProcessNoiseIsLow) {
  // The default process noise follows hand-held targets; a still one with low process
  // noise must average the sightings down. "Low" is relative to the sightings: at 10 Hz a
  // PSD of 0.05^2 m^2/s^3 lets the target wander 0.9 mm per frame on its own, so even the
  // optimal filter keeps 1.7 mm per axis (3 mm in all) from 2 mm sightings. 1e-4 m/s^2/sqrt(Hz)
  // is a target at rest.
  TrackerSettings settings;
  settings.acceleration_noise = 1e-4;
  Tracker tracker(TwoTargets(), settings);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.002);
  const Eigen::Vector3d p(0.7, 0.1, 1.1);
  for (int k = 0; k < 100; ++k) {
    const TagSighting s =
        Sighting(1, p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)), 0.002);
    tracker.Update(k * kFrameNs, std::span(&s, 1));
  }
  const TrackedTarget target = tracker.Predict(1, 99 * kFrameNs);
  EXPECT_LT((target.p_BT - p).norm(), 0.0015)
      << "filtered error must be well below one sighting's 3.5 mm rms";
  // The filter's own covariance is the optimal one for its model.
  const double r = 0.002 * 0.002 + settings.min_measurement_sigma_m * settings.min_measurement_sigma_m;
  const double expected_var =
      RiccatiPositionVariance(settings.acceleration_noise * settings.acceleration_noise, r, 0.1,
                              settings.initial_velocity_sigma * settings.initial_velocity_sigma, 100);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(target.covariance_p_BT(a, a), expected_var, 1e-3 * expected_var)
        << "axis " << a << ": the tracker's covariance must follow the Riccati recursion";
  }
}

TEST(Tracker, OutlierIsGatedAndAPersistentJumpIsReacquired) {
  TrackerSettings settings;
  Tracker tracker(TwoTargets(), settings);
  const Eigen::Vector3d p(0.8, 0, 1.0), far(0.8, 0.5, 1.0);
  std::int64_t t = 0;
  for (int k = 0; k < 10; ++k, t += kFrameNs) {
    const TagSighting s = Sighting(0, p);
    tracker.Update(t, std::span(&s, 1));
  }
  TagSighting jump = Sighting(0, far);
  tracker.Update(t, std::span(&jump, 1));
  EXPECT_LT((tracker.Predict(0, t).p_BT - p).norm(), 1e-3) << "a single 0.5 m jump is an outlier";
  EXPECT_EQ(tracker.tracks()[0].rejections, 1u);
  for (int k = 1; k <= settings.reacquire_after_rejections; ++k) {
    t += kFrameNs;
    tracker.Update(t, std::span(&jump, 1));
  }
  EXPECT_LT((tracker.Predict(0, t).p_BT - far).norm(), 1e-3)
      << "after " << settings.reacquire_after_rejections << " rejections the filter restarts there";
}

// With the sigma bound lifted, the time bounds alone: an unseen target is a prediction
// (coasting) up to lost_after_s, then lost and held.
TEST(Tracker, UnseenTargetCoastsThenIsLostAndHeld) {
  TrackerSettings settings;
  settings.coast_after_s = 0.15;
  settings.lost_after_s = 0.6;
  settings.max_extrapolation_s = 0.25;
  settings.max_coast_sigma_m = 1e9;
  Tracker tracker(TwoTargets(), settings);
  const Eigen::Vector3d p0(0.8, 0, 1.0), v(0.2, 0, 0);
  std::int64_t t = 0;
  for (int k = 0; k < 20; ++k, t += kFrameNs) {
    const TagSighting s = Sighting(0, p0 + v * (t * 1e-9));
    tracker.Update(t, std::span(&s, 1));
  }
  const std::int64_t last = t - kFrameNs;
  const Eigen::Vector3d p_last = p0 + v * (last * 1e-9);
  tracker.Update(t, {});  // nothing seen
  EXPECT_FALSE(tracker.Predict(0, t).visible);
  EXPECT_EQ(tracker.Predict(0, last + 100'000'000).state, TrackState::kTracking);
  EXPECT_FALSE(tracker.Predict(0, last + 100'000'000).visible) << "unseen: a prediction";
  EXPECT_EQ(tracker.Predict(0, last + 200'000'000).state, TrackState::kCoasting);
  // Extrapolation stops at max_extrapolation_s past the last sighting.
  const TrackedTarget coasting = tracker.Predict(0, last + 500'000'000);
  EXPECT_EQ(coasting.state, TrackState::kCoasting);
  EXPECT_LT((coasting.p_BT - (p_last + v * 0.25)).norm(), 2e-3);
  const TrackedTarget lost = tracker.Predict(0, last + 700'000'000);
  EXPECT_EQ(lost.state, TrackState::kLost);
  EXPECT_EQ(lost.v_BT, Eigen::Vector3d::Zero()) << "a lost target is held, not extrapolated";
  EXPECT_LT((lost.p_BT - p_last).norm(), 1e-3);
  EXPECT_NEAR(lost.age_s, 0.7, 1e-12);
}

// The default bound: the prediction of an unseen target is handed on only while its position
// sigma stays within max_coast_sigma_m; the sigma grows with the age, and past the bound the
// target is lost (held at its last sighting) long before lost_after_s.
TEST(Tracker, UnseenTargetIsLostOnceItsPositionSigmaExceedsTheBound) {
  TrackerSettings settings;
  settings.acceleration_noise = 0.3;  // a slow target: its prediction stays trusted a while
  Tracker tracker(TwoTargets(), settings);
  const Eigen::Vector3d p0(0.8, 0, 1.0), v(0.1, 0, 0);
  std::int64_t t = 0;
  for (int k = 0; k < 30; ++k, t += kFrameNs) {
    const TagSighting s = Sighting(0, p0 + v * (t * 1e-9));
    tracker.Update(t, std::span(&s, 1));
  }
  const std::int64_t last = t - kFrameNs;
  tracker.Update(t, {});
  double previous_sigma = 0;
  std::int64_t lost_at = -1;
  for (std::int64_t age = 10'000'000; age <= 590'000'000; age += 10'000'000) {
    const TrackedTarget target = tracker.Predict(0, last + age);
    if (target.state == TrackState::kLost) {
      lost_at = age;
      EXPECT_EQ(target.v_BT, Eigen::Vector3d::Zero());
      EXPECT_LT((target.p_BT - (p0 + v * (last * 1e-9))).norm(), 1e-3) << "held at the last sighting";
      break;
    }
    EXPECT_NE(target.state, TrackState::kLost) << "age " << age;
    EXPECT_FALSE(target.visible);
    EXPECT_GT(target.position_sigma_m, previous_sigma) << "the covariance grows; age " << age;
    EXPECT_LE(target.position_sigma_m, settings.max_coast_sigma_m);
    EXPECT_NEAR(target.position_sigma_m, std::sqrt(target.covariance_p_BT.trace()), 1e-12);
    previous_sigma = target.position_sigma_m;
  }
  ASSERT_GT(lost_at, 0) << "lost before lost_after_s";
  EXPECT_GT(lost_at, 100'000'000) << "a slow target's prediction is trusted past one frame";
  // With the default (hand-motion) acceleration noise one missed 10 Hz frame is already too much.
  Tracker fast(TwoTargets());
  for (std::int64_t k = 0; k < 30; ++k) {
    const TagSighting s = Sighting(0, p0 + v * (k * kFrameNs * 1e-9));
    fast.Update(k * kFrameNs, std::span(&s, 1));
  }
  fast.Update(30 * kFrameNs, {});
  EXPECT_EQ(fast.Predict(0, 30 * kFrameNs).state, TrackState::kLost);
}

// Two gated-out sightings that agree restart the filter at the second: a target that jumped.
TEST(Tracker, AJumpSeenTwiceIsReacquiredAtTheSecondSighting) {
  Tracker tracker(TwoTargets());
  const Eigen::Vector3d near(0.8, 0, 1.0), far(1.8, 0, 1.0);
  std::int64_t t = 0;
  for (int k = 0; k < 10; ++k, t += kFrameNs) {
    const TagSighting s = Sighting(0, near);
    tracker.Update(t, std::span(&s, 1));
  }
  const TagSighting jump = Sighting(0, far);
  tracker.Update(t, std::span(&jump, 1));
  EXPECT_FALSE(tracker.tracks()[0].visible) << "one sighting a metre away is an outlier";
  t += kFrameNs;
  tracker.Update(t, std::span(&jump, 1));
  EXPECT_TRUE(tracker.tracks()[0].visible);
  EXPECT_LT((tracker.Predict(0, t).p_BT - far).norm(), 1e-3);
}

TEST(Tracker, NeverSeenTargetIsLostWithInfiniteAge) {
  const Tracker tracker(TwoTargets());
  std::array<TrackedTarget, 2> out;
  tracker.Predict(0, out);
  for (const TrackedTarget& t : out) {
    EXPECT_EQ(t.state, TrackState::kLost);
    EXPECT_TRUE(std::isinf(t.age_s));
    EXPECT_FALSE(t.visible);
  }
  EXPECT_EQ(out[1].id, 1);
  EXPECT_EQ(out[1].hand, datasets::Hand::kLeft);
}

TEST(Tracker, OnlyTriangulatedSightingsAreMeasurements) {
  Tracker tracker(TwoTargets());
  TagSighting one_eye = Sighting(0, Eigen::Vector3d(1, 0, 1));
  one_eye.status = SightingStatus::kLeftOnly;
  tracker.Update(0, std::span(&one_eye, 1));
  EXPECT_FALSE(tracker.tracks()[0].initialized) << "a one-eye sighting has no depth";
}

TEST(Tracker, OlderFrameIsRejectedAsOutOfOrder) {
  Tracker tracker(TwoTargets());
  const TagSighting s = Sighting(0, Eigen::Vector3d(1, 0, 1));
  ASSERT_EQ(tracker.Update(5 * kFrameNs, std::span(&s, 1)), UpdateStatus::kOk);
  const TagSighting moved = Sighting(0, Eigen::Vector3d(1, 0.01, 1));
  EXPECT_EQ(tracker.Update(4 * kFrameNs, std::span(&moved, 1)), UpdateStatus::kOutOfOrder);
  EXPECT_EQ(tracker.Update(5 * kFrameNs, std::span(&moved, 1)), UpdateStatus::kOutOfOrder);
  EXPECT_EQ(tracker.tracks()[0].sightings, 1u) << "the out-of-order frames changed nothing";
}

TEST(Tracker, LostAfterBelowCoastAfterIsRejected) {
  TrackerSettings bad;
  bad.lost_after_s = 0.1;  // below coast_after_s
  EXPECT_THROW(Tracker(TwoTargets(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace pointguard::perception

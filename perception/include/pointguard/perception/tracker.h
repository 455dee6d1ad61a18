#pragma once
// Per-target constant-velocity Kalman filters over the stereo sightings, with outlier gating,
// a staleness age and a lost state, and prediction to any query time (the 200 Hz controller
// asks for the target at its own tick: latency compensation).
//
// State per target: p_BT, v_BT in B; white-acceleration process noise. A sighting enters
// with its own covariance (from the stereo fit), floored. States, by the age since the last
// accepted sighting: tracking (age <= coast_after_s), coasting (extrapolated, up to
// lost_after_s), lost (what a lost target means is the consumer's decision: the app's
// LostTargetPolicy). A target the latest frame did not sight is a prediction (visible false)
// and is lost as soon as its position sigma exceeds max_coast_sigma_m: a guess centimetres off
// is never handed on as a target.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/stereo_tag_detector.h"

namespace pointguard::perception {

enum class TrackState { kTracking, kCoasting, kLost };
std::string_view TrackStateName(TrackState state);  // "tracking" | "coasting" | "lost"

struct TrackerSettings {
  double acceleration_noise = 3.0;    // sqrt of the white-acceleration PSD [m/s^2/sqrt(Hz)]
  double initial_velocity_sigma = 1.0;  // [m/s]
  double min_measurement_sigma_m = 0.0005;  // floor of a sighting's standard deviation [m]
  double gate_chi2 = 16.27;           // Mahalanobis gate (3 DOF, 99.9 %)
  int reacquire_after_rejections = 3; // consecutive gated-out sightings restart the filter
  double coast_after_s = 0.15;        // older than this: coasting [s]
  double lost_after_s = 0.6;          // older than this: lost [s]
  // A target unseen in the latest frame whose predicted position sigma (sqrt of the trace of
  // its covariance) exceeds this is lost [m]. With the default acceleration noise one missed 10 Hz frame
  // already exceeds it: the constant-velocity guess of a hand-held target is not trusted.
  double max_coast_sigma_m = 0.05;
  // Two consecutive gated-out sightings this close to each other [m] restart the filter at
  // the second (a target that jumped, e.g. stepped back), before reacquire_after_rejections.
  double reacquire_agreement_m = 0.02;
  double max_extrapolation_s = 0.25;  // predictions never extrapolate further past a sighting [s]
};

// Throws std::invalid_argument naming the field and value when a setting is out of range.
void ValidateTrackerSettings(const TrackerSettings& settings);

// The filter of one target (plain data: copy it to hand it to another thread).
struct TargetTrack {
  int id = 0;
  datasets::Hand hand = datasets::Hand::kRight;
  bool initialized = false;
  std::int64_t t_ns = 0;                 // time of x and P: the last accepted sighting
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();  // [p_BT; v_BT]
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();
  int consecutive_rejections = 0;
  Eigen::Vector3d p_BT_rejected = Eigen::Vector3d::Zero();  // the latest gated-out sighting [m]
  bool visible = false;                  // the latest frame gave an accepted sighting
  std::size_t sightings = 0, rejections = 0;
};

// A target as the consumer sees it at `stamp_ns`.
// Invariant: state == kLost  =>  v_BT == 0 and p_BT is the estimate at the last sighting
// (or zero when never seen, with age_s infinite); otherwise p_BT/v_BT are the filter's
// estimate extrapolated to min(stamp_ns, last sighting + max_extrapolation_s) with its
// covariance propagated to stamp_ns; a target unseen in the latest frame that is not lost
// has position_sigma_m <= max_coast_sigma_m.
struct TrackedTarget {
  int id = 0;
  datasets::Hand hand = datasets::Hand::kRight;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d v_BT = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Matrix3d covariance_p_BT = Eigen::Matrix3d::Zero();  // [m^2]
  bool visible = false;  // sighted in the latest frame
  TrackState state = TrackState::kLost;
  double age_s = 0;      // since the last accepted sighting [s]
  double position_sigma_m = 0;  // sqrt(trace(covariance_p_BT)) [m]
  std::int64_t stamp_ns = 0;
};

// Pure: the track seen at t_ns. Allocation-free (callable from the control thread).
TrackedTarget PredictTrack(const TargetTrack& track, const TrackerSettings& settings,
                           std::int64_t t_ns);
// The filter's extrapolation whatever its sigma (the state still lost past lost_after_s):
// where to search for a target that is not trusted enough to be handed on.
TrackedTarget PredictTrackForSearch(const TargetTrack& track, const TrackerSettings& settings,
                                    std::int64_t t_ns);

enum class UpdateStatus { kOk, kOutOfOrder };

class Tracker {
 public:
  // One track per target of targets0, in its order.
  Tracker(const datasets::TargetsDescription& targets, const TrackerSettings& settings = {});

  // The measurement step of one frame at t_ns. Frames must come in increasing time: an older
  // one changes nothing and returns kOutOfOrder. Only kTriangulated sightings are measurements.
  UpdateStatus Update(std::int64_t t_ns, std::span<const TagSighting> sightings);

  // Every target at t_ns, into out (out.size() == size()). Allocation-free.
  void Predict(std::int64_t t_ns, std::span<TrackedTarget> out) const;
  TrackedTarget Predict(std::size_t index, std::int64_t t_ns) const;

  std::size_t size() const { return tracks_.size(); }
  const std::vector<TargetTrack>& tracks() const { return tracks_; }
  const TrackerSettings& settings() const { return settings_; }
  std::int64_t last_update_ns() const { return last_update_ns_; }

 private:
  TrackerSettings settings_;
  std::vector<TargetTrack> tracks_;
  std::int64_t last_update_ns_ = 0;
  bool updated_ = false;
};

}  // namespace pointguard::perception

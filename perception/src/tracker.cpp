#include "pointguard/perception/tracker.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace pointguard::perception {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr double kNsToS = 1e-9;

// Constant-velocity propagation of (x, P) by dt [s].
void Propagate(double dt, double q, Vector6d& x, Matrix6d& P) {
  if (dt <= 0) return;
  Matrix6d F = Matrix6d::Identity();
  F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  x = F * x;
  Matrix6d Q;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Q << dt * dt * dt / 3 * I, dt * dt / 2 * I, dt * dt / 2 * I, dt * I;
  P = F * P * F.transpose() + q * Q;
}

}  // namespace

std::string_view TrackStateName(TrackState state) {
  switch (state) {
    case TrackState::kTracking: return "tracking";
    case TrackState::kCoasting: return "coasting";
    case TrackState::kLost: return "lost";
  }
  return "unknown";
}


void ValidateTrackerSettings(const TrackerSettings& s) {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw std::invalid_argument("tracker: " + field + ": " + std::to_string(value) + " " + rule);
  };
  if (!(s.acceleration_noise > 0)) fail("acceleration_noise", s.acceleration_noise, "must be > 0");
  if (!(s.initial_velocity_sigma > 0)) fail("initial_velocity_sigma", s.initial_velocity_sigma, "must be > 0");
  if (!(s.min_measurement_sigma_m > 0)) fail("min_measurement_sigma_m", s.min_measurement_sigma_m, "must be > 0");
  if (!(s.gate_chi2 > 0)) fail("gate_chi2", s.gate_chi2, "must be > 0");
  if (s.reacquire_after_rejections < 1) fail("reacquire_after_rejections", s.reacquire_after_rejections, "must be >= 1");
  if (!(s.coast_after_s > 0)) fail("coast_after_s", s.coast_after_s, "must be > 0");
  if (!(s.lost_after_s > s.coast_after_s)) fail("lost_after_s", s.lost_after_s, "must be above coast_after_s");
  if (!(s.max_extrapolation_s >= 0)) fail("max_extrapolation_s", s.max_extrapolation_s, "must be >= 0");
  if (!(s.max_coast_sigma_m > 0)) fail("max_coast_sigma_m", s.max_coast_sigma_m, "must be > 0");
  if (!(s.reacquire_agreement_m >= 0)) fail("reacquire_agreement_m", s.reacquire_agreement_m, "must be >= 0");
}

namespace {

TrackedTarget Predict(const TargetTrack& track, const TrackerSettings& settings, std::int64_t t_ns,
                      bool bound_sigma) {
  TrackedTarget out;
  out.id = track.id;
  out.hand = track.hand;
  out.stamp_ns = t_ns;
  if (!track.initialized) {
    out.state = TrackState::kLost;
    out.age_s = std::numeric_limits<double>::infinity();
    return out;
  }
  out.age_s = static_cast<double>(t_ns - track.t_ns) * kNsToS;
  out.visible = track.visible && t_ns >= track.t_ns &&
                out.age_s <= settings.coast_after_s;
  if (out.age_s > settings.lost_after_s) {
    out.state = TrackState::kLost;
    // Hold the estimate of the last sighting (the filter's state is kept at that time).
    out.p_BT = track.x.head<3>();
    out.covariance_p_BT = track.P.topLeftCorner<3, 3>();
    out.position_sigma_m = std::sqrt(std::max(0.0, out.covariance_p_BT.trace()));
    return out;
  }
  out.state = out.age_s > settings.coast_after_s ? TrackState::kCoasting : TrackState::kTracking;
  // Extrapolate at most max_extrapolation_s past the last sighting (and never backwards
  // further than the state's own time: the state is only valid forwards).
  const std::int64_t horizon_ns =
      track.t_ns + static_cast<std::int64_t>(settings.max_extrapolation_s * 1e9);
  const std::int64_t target_ns = std::min(t_ns, horizon_ns);
  Vector6d x = track.x;
  Matrix6d P = track.P;
  const double dt = static_cast<double>(target_ns - track.t_ns) * kNsToS;
  if (dt >= 0) {
    Propagate(dt, settings.acceleration_noise * settings.acceleration_noise, x, P);
  } else {
    x.head<3>() += dt * x.tail<3>();  // a query a little older than the state: rewind linearly
  }
  out.p_BT = x.head<3>();
  out.v_BT = x.tail<3>();
  if (t_ns > target_ns) {
    // Held at the horizon, the position grows no more certain: its covariance keeps growing.
    Vector6d x_full = track.x;
    P = track.P;
    Propagate(static_cast<double>(t_ns - track.t_ns) * kNsToS,
              settings.acceleration_noise * settings.acceleration_noise, x_full, P);
  }
  out.covariance_p_BT = P.topLeftCorner<3, 3>();
  out.position_sigma_m = std::sqrt(std::max(0.0, out.covariance_p_BT.trace()));
  // A target the latest frame did not sight is a guess: handed on while its sigma allows.
  // (Between two frames a sighted target only ages: that is latency, not a miss.)
  if (!track.visible) {
    if (bound_sigma && out.position_sigma_m > settings.max_coast_sigma_m) {
      out.state = TrackState::kLost;
      out.p_BT = track.x.head<3>();
      out.v_BT.setZero();
      out.covariance_p_BT = track.P.topLeftCorner<3, 3>();
      out.position_sigma_m = std::sqrt(std::max(0.0, out.covariance_p_BT.trace()));
    }
  }
  return out;
}

}  // namespace

TrackedTarget PredictTrack(const TargetTrack& track, const TrackerSettings& settings, std::int64_t t_ns) {
  return Predict(track, settings, t_ns, true);
}

TrackedTarget PredictTrackForSearch(const TargetTrack& track, const TrackerSettings& settings,
                                    std::int64_t t_ns) {
  return Predict(track, settings, t_ns, false);
}

Tracker::Tracker(const datasets::TargetsDescription& targets, const TrackerSettings& settings)
    : settings_(settings) {
  ValidateTrackerSettings(settings_);
  for (const datasets::TargetSpec& spec : targets.targets) {
    TargetTrack track;
    track.id = spec.id;
    track.hand = spec.hand;
    tracks_.push_back(track);
  }
}

UpdateStatus Tracker::Update(std::int64_t t_ns, std::span<const TagSighting> sightings) {
  if (updated_ && t_ns <= last_update_ns_) return UpdateStatus::kOutOfOrder;
  updated_ = true;
  last_update_ns_ = t_ns;
  const double q = settings_.acceleration_noise * settings_.acceleration_noise;
  const double floor_var = settings_.min_measurement_sigma_m * settings_.min_measurement_sigma_m;
  for (TargetTrack& track : tracks_) {
    track.visible = false;
    const TagSighting* sighting = nullptr;
    for (const TagSighting& s : sightings) {
      if (s.id == track.id && s.status == SightingStatus::kTriangulated) sighting = &s;
    }
    if (sighting == nullptr) continue;
    Eigen::Matrix3d R = sighting->covariance_p_BT;
    R.diagonal().array() += floor_var;
    const double age_s = static_cast<double>(t_ns - track.t_ns) * kNsToS;
    bool restart = !track.initialized || age_s > settings_.lost_after_s ||
                   track.consecutive_rejections >= settings_.reacquire_after_rejections;
    if (!restart) {
      Vector6d x = track.x;
      Matrix6d P = track.P;
      Propagate(static_cast<double>(t_ns - track.t_ns) * kNsToS, q, x, P);
      const Eigen::Vector3d innovation = sighting->p_BT - x.head<3>();
      const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() + R;
      const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
      const double d2 = innovation.dot(S_ldlt.solve(innovation));
      if (d2 <= settings_.gate_chi2) {
        const Eigen::Matrix<double, 6, 3> K = P.leftCols<3>() * S_ldlt.solve(Eigen::Matrix3d::Identity());
        x += K * innovation;
        // Joseph form keeps P symmetric positive definite.
        Matrix6d IKH = Matrix6d::Identity();
        IKH.leftCols<3>() -= K;
        P = IKH * P * IKH.transpose() + K * R * K.transpose();
        track.x = x;
        track.P = P;
      } else {
        // Two gated-out sightings that agree are the target somewhere new, not an outlier.
        restart = track.consecutive_rejections > 0 &&
                  (sighting->p_BT - track.p_BT_rejected).norm() <= settings_.reacquire_agreement_m;
        ++track.consecutive_rejections;
        ++track.rejections;
        track.p_BT_rejected = sighting->p_BT;
        if (!restart) continue;  // an outlier: the track keeps its state and ages
      }
    }
    if (restart) {
      track.x << sighting->p_BT, Eigen::Vector3d::Zero();
      track.P.setZero();
      track.P.topLeftCorner<3, 3>() = R;
      track.P.bottomRightCorner<3, 3>().diagonal().setConstant(
          settings_.initial_velocity_sigma * settings_.initial_velocity_sigma);
    }
    track.initialized = true;
    track.t_ns = t_ns;
    track.consecutive_rejections = 0;
    track.visible = true;
    ++track.sightings;
  }
  return UpdateStatus::kOk;
}

void Tracker::Predict(std::int64_t t_ns, std::span<TrackedTarget> out) const {
  for (std::size_t i = 0; i < tracks_.size() && i < out.size(); ++i) {
    out[i] = PredictTrack(tracks_[i], settings_, t_ns);
  }
}

TrackedTarget Tracker::Predict(std::size_t index, std::int64_t t_ns) const {
  return PredictTrack(tracks_.at(index), settings_, t_ns);
}

}  // namespace pointguard::perception

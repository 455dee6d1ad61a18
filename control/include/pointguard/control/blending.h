#pragma once
// The blend of the paper (Eq. 1), its coefficient and zones (Eq. 14) and the virtual force (Eq. 3).
//
// f(d) is clamped to [0, 1]: Eq. 14 as printed grows past 1 below d_b, while the text makes the
// orange zone collision avoidance only (docs/paper-notes.md). f is continuous in d, so Eq. 1
// never jumps because d crosses a zone boundary, only when the closest pair's direction changes.

namespace pointguard::control {

// green: d > d_a (whole-body motion only); yellow: d_b < d <= d_a (blended);
// orange: d <= d_b (collision avoidance only).
enum class Zone { kGreen, kYellow, kOrange };

inline const char* ZoneName(Zone zone) {
  switch (zone) {
    case Zone::kGreen: return "green";
    case Zone::kYellow: return "yellow";
    case Zone::kOrange: return "orange";
  }
  return "green";
}

// Eq. 14 with the clamp: 0 above d_a, 1 at and below d_b, linear in between. Requires d_b < d_a.
inline double BlendingCoefficient(double d, double d_a, double d_b) {
  if (!(d <= d_a)) return 0.0;  // also for d = +inf (nothing evaluated)
  if (d <= d_b) return 1.0;
  return (d_a - d) / (d_a - d_b);
}

inline Zone ZoneOf(double d, double d_a, double d_b) {
  if (!(d <= d_a)) return Zone::kGreen;
  return d <= d_b ? Zone::kOrange : Zone::kYellow;
}

// Eq. 3: F = k (d_a - d) below d_a, else 0. With k in 1/s, F is a separation speed in m/s.
inline double VirtualForce(double d, double d_a, double k) { return d < d_a ? k * (d_a - d) : 0.0; }

// Eq. 1: qdot = f qdot_ca + (1 - f) qdot_wbm.
template <typename Vector>
void BlendVelocity(double f, const Vector& qdot_ca, const Vector& qdot_wbm, Vector& qdot) {
  qdot = f * qdot_ca + (1.0 - f) * qdot_wbm;
}

}  // namespace pointguard::control

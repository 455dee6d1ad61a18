# 60 s at 200 Hz (12,000 ticks) for the viewer's load-time test: both hands sweep to goals
# across the body and back every few seconds.
name: viewer_minute
description: a minute of reaching, for view.html's load time
duration: 60.0
initial:
  r_elbow: -0.6
  l_elbow: -0.6
events:
  - {t: 0.0, gaze: [1.0, 0.0, 0.9]}
  - {t: 0.0, hand: right, p_W: [0.35, -0.20, 0.95]}
  - {t: 0.0, hand: left, p_W: [0.35, 0.20, 0.95]}
  - {t: 6.0, hand: right, p_W: [0.30, 0.10, 0.85]}
  - {t: 6.0, hand: left, p_W: [0.30, -0.10, 0.85]}
  - {t: 12.0, hand: right, p_W: [0.45, -0.25, 1.10]}
  - {t: 12.0, hand: left, p_W: [0.40, 0.30, 0.70]}
  - {t: 18.0, hand: right, p_W: [0.20, -0.05, 0.80]}
  - {t: 18.0, hand: left, p_W: [0.25, 0.05, 1.00]}
  - {t: 24.0, hand: right, p_W: [0.50, -0.10, 0.90]}
  - {t: 24.0, hand: left, p_W: [0.50, 0.10, 0.90]}
  - {t: 30.0, hand: right, p_W: [0.30, 0.15, 0.95]}
  - {t: 30.0, hand: left, p_W: [0.30, 0.12, 0.70]}
  - {t: 36.0, hand: right, p_W: [0.35, -0.30, 0.75]}
  - {t: 36.0, hand: left, p_W: [0.35, 0.30, 0.75]}
  - {t: 42.0, hand: right, p_W: [0.25, 0.00, 1.05]}
  - {t: 42.0, hand: left, p_W: [0.40, 0.05, 0.80]}
  - {t: 48.0, hand: right, p_W: [0.45, -0.15, 0.85]}
  - {t: 48.0, hand: left, p_W: [0.45, 0.15, 0.85]}
  - {t: 54.0, hand: right, p_W: [0.30, -0.20, 0.95]}
  - {t: 54.0, hand: left, p_W: [0.30, 0.20, 0.95]}
gaze_capsules: false              # on, a goal that jumps lands its gaze capsule on the other hand (counted as a penetration)
gains: {}

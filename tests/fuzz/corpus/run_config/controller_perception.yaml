controller:
  d_a: 0.04
  gaze_radius: 0.05
  mode: paper
perception:
  rate_hz: 10
  latency_ms: 60
  lost_policy: return_to_rest
  roi_tracking: false
  quad_decimate: 2

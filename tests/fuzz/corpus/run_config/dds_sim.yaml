dds:
  enabled: false
  domain_id: 3
sim:
  duration_s: 2
  seed: 7
  noise_sigma: 1.5
  walk: true
  occlusion_avoidance: off

%YAML:1.0
sensor_type: targets
tag_family: tag25h9
tag_size: 0.05
targets:
  - id: 0
    hand: left

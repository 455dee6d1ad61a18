tag_family: tag36h11
tag_size: 0.08
targets:
  - {id: 3, hand: right}
  - {id: 7, hand: left}

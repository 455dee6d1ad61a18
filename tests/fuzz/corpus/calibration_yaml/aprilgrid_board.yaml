board: aprilgrid
tag_family: tag36h11
cols: 6
rows: 6
tag_size: 0.04
spacing: 0.012

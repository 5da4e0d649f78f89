image: ros_ok.pgm
resolution: 0.5
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 1.5
free_thresh: 0.196

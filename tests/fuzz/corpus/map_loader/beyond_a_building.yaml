image: m.pgm
resolution: 1e-9
origin: [1e300, 0, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

image: tiny.pgm
resolution: [0.5
origin: [1.0, -2.0, 0.0]

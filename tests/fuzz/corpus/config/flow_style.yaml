gravity_mps2: 9.81
segments: {thigh_length_m: 1e100, shank_length_m: -0.4}

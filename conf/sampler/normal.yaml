# Normal: independent Gaussian noise at every one of the H steps
name: normal
num_knots: null

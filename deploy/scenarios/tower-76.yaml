# amdtdc preset: a 76-storey tower in the spirit of the ASCE wind-excited benchmark
# (Yang, Agrawal, Samali & Wu, J. Eng. Mech. 130(4), 2004), built from public facts only:
# 306 m, 76 floors, 153,000 t, first frequencies 0.16, 0.765, 1.992, 3.79, 6.395 Hz, 1 %
# damping (second-hand figures, not checked against the benchmark's own files). The
# benchmark's wind-tunnel loads are not public here: the load is a synthetic across-wind
# force (wind.source: across), fully correlated over the height. See docs/model.md, "The
# 76-storey tower preset", for what is assumed and what this is not.
#
# The matrices are generated (a lumped shear-flexure cantilever, its five lowest frequencies
# set exactly); regenerate them with
#   amdtdc tower --out-prefix deploy/scenarios/tower-76
building:
  mass_matrix_csv: tower-76-mass.csv
  stiffness_matrix_csv: tower-76-stiffness.csv
  damping_ratios: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
  modes: 10                 # the 10 lowest modes and a residual (docs/model.md, "Reduced models")

wind:
  source: across
  seed: 1

controller:
  bhat_over_b: 5
  ref_freq_hz: 0.1
  ref_damping: 1.0
  tde: aligned

criteria:                   # the benchmark's evaluation floors; the AMD acts on floor 76
  accel_floors: [1, 30, 50, 55, 60, 65, 70, 75]
  upper_floors: [50, 55, 60, 65, 70, 75]
  reference_floor: 75

sim:
  dt_s: 0.001
  duration_s: 600
  output_every: 50          # timeseries.csv: 76 floors, every 50 ms

# amdtdc preset: the paper's 5-DOF building (Jang, Jung & Moon, Table 1) under Kaimal wind.
#
# Table 1 gives natural frequencies and damping ratios only. With all five floor masses 20 t,
# eight sets of story stiffnesses reproduce the five frequencies exactly (the inverse problem
# of a spring-mass chain is not unique). They are listed by
#   amdtdc fit-building --masses-kg 20000,20000,20000,20000,20000 --freqs-hz 0.52,1.73,2.95,3.68,5.38
# Rule that chose the set below: prefer stiffnesses that do not increase from bottom to top;
# none of the eight does (Table 1's frequencies with five equal 20 t floors admit no such
# building), so the set with the smallest spread max k / min k (4.84) is taken: solution 2 of 8,
# max relative frequency error 4e-16. It stiffens towards the roof.
building:
  floor_mass_kg: [20000, 20000, 20000, 20000, 20000]
  story_stiffness_n_per_m: [1939328.80295, 3055335.93875, 2990899.42473, 5090106.05652, 9391019.00296]
  damping_ratios: [0.0198, 0.0201, 0.0198, 0.0193, 0.0198]   # Table 1, as fractions

wind:
  source: kaimal
  seed: 1
  floors: same              # the paper applies one wind load to every floor

controller:
  bhat_over_b: 5            # b̂ = n/m_n = 5/20000 = 2.5e-4 1/kg = 5 b_r (Eq. 27, Fig. 7)
  ref_freq_hz: 0.1
  ref_damping: 1.0
  tde: aligned

sim:
  dt_s: 0.001
  duration_s: 600

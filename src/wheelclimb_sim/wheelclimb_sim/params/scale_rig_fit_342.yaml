# The one-fifth scale Princeton rig, IDENTIFIED from its own measurements (issue 18): scale_rig
# with the unknowns marked IDENTIFIED as `python -m wheelclimb_sim.identification blocks` fitted
# them on 24 Dec 2026 (docs/identification.md): the 3.4.2 block (pause, flange contact period,
# peak L, deceleration; held force 50.56 N, a nuisance of that run, not a parameter) by
# differential evolution, then the Process C critical speed over the yaw spring. The quasisteady
# limits were not fitted (docs/identification.md, "What conflicts"); the pause misses (7.9 ms
# against 22 +- 6).
# Every other value is scale_rig's, with its source below.
name: scale_rig_fit_342             # the set's built-in name: scale_rig identified on 3.4.2 + 4.4
profile_pair: scale_rig             # AAR 1:20 wheel / 132 lb rail scaled 1/5, gauge 287 mm (App. B)

wheelset_mass_kg: 11.2              # section 3.4.2: -0.2 g deceleration "corresponds to an inertial
                                    # force of about -22 N" -> 22 / (0.2 * 9.807) = 11.2 kg
truck_mass_kg: 22.4                 # similarity: 2928 kg x lm (lateral linkage mass, App. B.1)
wheelset_roll_inertia_kgm2: 0.208   # similarity: 680 kg m^2 x 3.060e-4
wheelset_spin_inertia_kgm2: 0.0416  # similarity: 136 kg m^2 x 3.060e-4
wheelset_yaw_inertia_kgm2: 0.208    # similarity: 680 kg m^2 x 3.060e-4

friction_coefficient: 0.497         # IDENTIFIED (3.4.2 block); bounds 0.2-0.52 (App. B)
youngs_modulus_pa: 2.35e+9          # polycarbonate (Lexan) tensile modulus 2.35 GPa, ISO 527
                                    # (SABIC Lexan datasheet; 2.0-2.4 GPa generic)
poisson_ratio: 0.37                 # polycarbonate, generic property tables (docs/parameters.md)
axle_load_n: 44.0                   # 2 x 22 N nominal wheel load (sections 3.4.2, C.2)

forward_speed_mps: 3.0              # model speed of the report's step-force tests (Figs 4.11, 4.13)
max_forward_speed_mps: 12.2         # Appendix B.1: carriage maximum velocity 12.2 m/s

primary_lateral_stiffness_npm: 1.89e+4   # similarity: 1.17e7 N/m x 1.618e-3
primary_lateral_damping_nspm: 205.0      # similarity: 5.84e4 N s/m x 3.518e-3
primary_vertical_stiffness_npm: 3.24e+3  # similarity: 2.0e6 N/m x 1.618e-3
primary_vertical_damping_nspm: 141.0     # similarity: 4.0e4 N s/m x 3.518e-3
primary_roll_stiffness_nmprad: 0.479     # similarity: 7.4e3 N m/rad x 6.471e-5
primary_roll_damping_nmsprad: 0.0211     # similarity: 1.5e2 N m s/rad x 1.407e-4
primary_yaw_stiffness_nmprad: 144.0      # IDENTIFIED on 4.4's ~6 m/s critical speed (Process C
                                         # block); bounds 20-400 (docs/parameters.md)
primary_yaw_damping_nmsprad: 0.0         # App. B.5: a linear yaw spring, no yaw damper
axle_drag_damping_nmsprad: 0.0           # section 3.1.4: pitch moments set to zero

truck_yaw_rad: 0.0                  # rig linkage keeps the balance parallel to the track (App. B.1)
steering_moment_nm: 0.0             # no steering moment applied
roll_moment_nm: 0.0                 # Process B tests at zero roll moment (section 3.4.2)

actuator_time_constant_s: 0.125     # section 3.4.1: pneumatic actuator, first-order lag of 125 ms
actuator_max_force_n: 90.0          # App. C.2: largest lateral impulse load measured, 90 N
initial_lateral_offset_m: 1.945e-3  # IDENTIFIED (3.4.2 block): the fixture's start "near the
                                    # opposite (left) rail" (3.4.2); bounds 0.5-2.0 mm
stop_lateral_displacement_m: 0.004  # Appendix D's 20 mm stop scaled 1/5

sample_rate_hz: 400.0               # Appendix C.3: digitised at 400 Hz (Phase One: 200 Hz)
filter_cutoff_hz: 100.0             # Appendix C.2/C.3: 100 Hz (Phase One: 25 Hz, App. B.3)
filter_order: 3                     # Appendix C.2: three-pole Bessel active low-pass filters
accelerometer_noise_std_mps2: 0.05  # assumption: ~0.5 % of a +-1 g range (FM-tape chain ~45 dB)
accelerometer_bias_mps2: 0.0        # ideal calibration by default
force_noise_std_n: 0.2              # assumption: 0.2 % of the 90 N range (C.2 calibration +-10 %)
force_bias_n: 0.0                   # ideal calibration by default

# Elastic contact and compliant track (docs/parameters.md, "Track and contact").
rail_lateral_stiffness_npm: 8.9e+5  # App. B: 0.125 mm lateral deflection for 111 N on one rail
rail_lateral_damping_nspm: 133.0    # choice: 10 % of critical on the modal mass (not in the report)
rail_lateral_modal_mass_kg: 0.5     # choice: ~1 m of 1/5-scale rail with its share of the track
                                    # structure (not in the report; 150 Hz lateral mode)
rail_vertical_stiffness_npm: 1.78e+6  # App. B: 0.125 mm vertical for 445 N on both rails, halved
rail_vertical_damping_nspm: 189.0   # choice: 10 % of critical on the modal mass
rail_vertical_modal_mass_kg: 0.5    # choice, as the lateral one (300 Hz vertical mode)
contact_restitution: 0.932          # IDENTIFIED (3.4.2 block; moves no target); bounds 0.5-0.95
contact_restitution_speed_mps: 0.05 # the rig's flange approach speeds, 0.02-0.1 m/s (3.4.2)
hold_stop_stiffness_npm: 1.0e+6     # B.5 stops / 4.4 retaining wheels: choice, about the rail's
hold_stop_damping_nspm: 3.3e+3      # choice: half critical on the 11.2 kg wheelset
lateral_load_height_m: -0.0914      # App. B: the linkage reaches the wheelset through the gimbal's
                                    # roll bearing, whose axis (the balance's) is colinear with the
                                    # contact points when centred: one rolling radius (91.4 mm)
                                    # below the axle (elastic model only; parameters.py)
wheel_lateral_stiffness_npm: 3.819e+4  # IDENTIFIED (3.4.2 block): series compliance; bounds
                                       # 3e4-1e7 N/m (docs/parameters.md)
wheel_lateral_damping_nspm: 112.0   # IDENTIFIED: loss factor 0.1712 x sqrt(k_u m_w) (0.005-0.2)
wheel_tread_mass_kg: 0.2            # the tread's share of the wheel (held, docs/parameters.md)

# Full-scale passenger car of the report's simulations (FRA report, section 3.3.1, Table 3.1:
# "a typical high speed passenger car described in [20]"). SI units. Every value names its source;
# corrections of OCR'd Table 3.1 values are explained in src/wheelclimb_sim/docs/parameters.md.
name: full_scale                     # the set's built-in name
profile_pair: full_scale            # new AAR 1:20 wheel on 132 lb RE rail (section 3.2)

wheelset_mass_kg: 1464.0            # Table 3.1 m_w
truck_mass_kg: 2928.0               # Table 3.1 m_t
wheelset_roll_inertia_kgm2: 680.0   # Table 3.1 I_xx
wheelset_spin_inertia_kgm2: 136.0   # Table 3.1 I_yy
wheelset_yaw_inertia_kgm2: 680.0    # Table 3.1 I_zz (= I_xx in the table)

friction_coefficient: 0.3           # Table 3.1 mu
youngs_modulus_pa: 2.0e+11          # Table 3.1 E (steel)
poisson_ratio: 0.3                  # Table 3.1 epsilon
axle_load_n: 1.36e+5                # Table 3.1 F_z0 (13.9 t axle; wheelset weight included)

forward_speed_mps: 50.0             # Table 3.1 V
max_forward_speed_mps: 100.0        # plausibility bound (360 km/h), not a report value

primary_lateral_stiffness_npm: 1.17e+7   # Table 3.1 K_y
primary_lateral_damping_nspm: 5.84e+4    # Table 3.1 B_y
primary_vertical_stiffness_npm: 2.0e+6   # Table 3.1 K_z
primary_vertical_damping_nspm: 4.0e+4    # Table 3.1 B_z
primary_roll_stiffness_nmprad: 7.4e+3    # Table 3.1 K_phi as printed (doubt: docs/parameters.md)
primary_roll_damping_nmsprad: 1.5e+2     # Table 3.1 B_phi as printed
primary_yaw_stiffness_nmprad: 5.43e+7    # Table 3.1 K_psi printed 5.43e4: CORRECTED, exponent 4 -> 7,
                                         # so the yaw stays < 0.5 mrad (section 3.3.2); see docs
primary_yaw_damping_nmsprad: 2.17e+5     # Table 3.1 B_psi printed 2.17e2: CORRECTED with K_psi (x1e3),
                                         # keeping the printed B/K = 4 ms; see docs
axle_drag_damping_nmsprad: 0.0           # WHSET BOMEGA; section 3.1.4: pitch moments set to zero

truck_yaw_rad: 0.0                  # Table 3.1 psi_t
steering_moment_nm: 0.0             # Table 3.1 M_zz0
roll_moment_nm: 0.0                 # Table 3.1 M_xx0

actuator_time_constant_s: 0.0       # section 3.3.1: step force applied directly to the truck frame
actuator_max_force_n: 2.72e+5       # bound on the applied force: 2 x axle load (no L/V limit is near 2)
initial_lateral_offset_m: 0.0       # section 3.3.2: runs start with wheelset and truck centred
stop_lateral_displacement_m: 0.020  # Appendix D main program: IF (ABS(Y(1)) .LT. 0.0200) continue

sample_rate_hz: 400.0               # rig Phase Two chain applied for comparability (Appendix C.3)
filter_cutoff_hz: 100.0             # Appendix C.2: three-pole Bessel, 100 Hz
filter_order: 3                     # Appendix C.2
accelerometer_noise_std_mps2: 0.05  # assumption: ~0.5 % of a +-1 g range (FM-tape chain ~45 dB)
accelerometer_bias_mps2: 0.0        # ideal calibration by default
force_noise_std_n: 600.0            # rig's 0.2 N scaled by the force scale 1/3.235e-4 (docs)
force_bias_n: 0.0                   # ideal calibration by default

# Elastic contact and compliant track (docs/parameters.md, "Track and contact").
rail_lateral_stiffness_npm: 4.3e+7  # commonly quoted vehicle-track set, source NOT confirmed
                                    # (../shared/notes/elastic-contact.md); docs/parameters.md
rail_lateral_damping_nspm: 2.4e+5   # the same set (unconfirmed)
rail_lateral_modal_mass_kg: 67.0    # choice: rail mass 65.5 kg/m over 1/beta = 1.03 m (below)
rail_vertical_stiffness_npm: 5.7e+7 # Winkler beam 2u/beta (Hetenyi 1946), u = 27.6 MN/m^2
                                    # (4000 lb/in/in wood-tie track), EI = 7.7e6 N m^2 (132 lb RE)
rail_vertical_damping_nspm: 3.7e+4  # choice: 30 % of critical on the modal mass
rail_vertical_modal_mass_kg: 67.0   # choice: rail mass per metre over beta (0.97 /m)
contact_restitution: 0.9            # choice: steel on steel, low-speed impact
contact_restitution_speed_mps: 0.2  # choice: flange approach speeds of the 3.3.2 runs
hold_stop_stiffness_npm: 0.0        # no stop: the full-scale runs start centred (3.3.2)
hold_stop_damping_nspm: 0.0         # no stop (above)
lateral_load_height_m: 0.0          # eq 3.25 (r-bar F_SY): the primary suspension acts at the
                                    # journals, on the axle's centre line (3.1.4, Fig. 3.4)
wheel_lateral_stiffness_npm: 0.0    # none: the tread moves with the wheelset (the nominal model,
                                    # issue 11); identification bounds in docs/parameters.md
wheel_lateral_damping_nspm: 0.0     # none (above)
wheel_tread_mass_kg: 100.0          # the tread's share of the wheel (unused without the spring)

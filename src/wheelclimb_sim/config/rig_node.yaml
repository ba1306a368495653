# rig_node's parameters, every one at its default (docs/parameters.md, "rig_node's parameters"):
# copy this file, change what you need, and start the node with
#   rig_node --ros-args --params-file rig_node.yaml
# (installed as share/wheelclimb_sim/config/rig_node.yaml). Units are in the names; a name the
# node does not declare would be ignored by ROS, so test_rig_parameters_doc.py checks every key.
rig_node:
  ros__parameters:
    parameter_set: scale_rig        # physical parameter set: scale_rig, full_scale or a YAML path
    contact_model: rigid            # rigid (WHSET) or elastic
    real_time_factor: 1.0           # publication pace: 1 real time, 0 as fast as possible
    publish_clock: true             # the samples' time on /clock (for use_sim_time nodes)
    measurement_noise: true         # the set's sensor noise and bias
    noise_seed: 0                   # combined with each run id
    force_target: wheelset          # wheelset (the rig's actuator) or truck
    default_duration_s: 1.0         # run length when a StartRun asks none
    run_gap_s: 0.5                  # stamp gap between runs
    track_misalignment_start_m: 0.5 # distance to the perturbed track section
    frame_id: wheelset              # header.frame_id of the samples
    first_run_subscriber_wait_s: 5.0 # first run: longest wait for the Imu and wheel-forces subscribers

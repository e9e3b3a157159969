# An example of tuning storey map to one site: the test site's simulated survey (storey map
# out/survey -o maps --config examples/test-site/slam.yaml). The defaults need no such file:
# the demo maps the survey with them (lab / corridor / street ATE 1.6 / 2.5 / 3.4 cm; walls
# 98.4 % recall, 91.7 % precision). These settings were tuned by hand against the survey's
# truth, and on the survey alone they are a little better (1.3 / 2.8 / 2.7 cm; 98.5 % and
# 100 %). What they say of this site: the simulated odometry is good, so the motion model's
# calibration is off and local SLAM's prior holds more; local SLAM is good, so the graph holds
# its scans' poses tightly; the street sees one long facade and the corridor two long walls,
# so their scans close no loops and keep the prediction along the walls. On the real logs
# these settings do worse than the defaults (docs/slam.md, the mechanism table: a scan's pose
# held tighter, fhw 0.48 to 1.05 m), which is why they are a tuning and not the defaults.
# (The IMU's rotation sigmas it once set are now the defaults' wherever an IMU turns the
# prediction: local_matching.imu_rotation_sigma_per_radian and _per_metre.)
local_matching:
  calibration_window: 0
  prior_weight: 0.3
  degenerate_conditioning: 0.2
  degenerate_prior_weight: 1
loop_closure:
  min_conditioning: 0.2
pose_graph:
  consecutive_translation_sigma: 0.02
  consecutive_rotation_sigma_deg: 0.3
  submap_translation_sigma: 0.02
  submap_rotation_sigma_deg: 0.3

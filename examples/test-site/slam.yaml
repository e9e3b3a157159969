# storey map settings for the test site's simulated survey (storey map out/survey -o maps
# --config examples/test-site/slam.yaml). The street level sees one long facade: its scans fix
# no position along it, so there the prediction (good simulated odometry) holds the pose, and
# such scans close no loops. The Intel log, whose odometry is poor and whose corridors look
# alike to this measure, maps best without (the defaults).
local_matching:
  degenerate_conditioning: 0.2
  degenerate_prior_weight: 1
loop_closure:
  min_conditioning: 0.2

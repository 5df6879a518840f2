# The 9-DOF exoskeleton's dimensions (DH Table I of Tsai et al. with the values it leaves open).
# Lengths in metres. d6 (robot upper arm) and a7 (robot forearm) are set per patient by
# `rehab-robot urdf --patient FILE`; these are the defaults used for urdf/exo9.urdf.
# Why these numbers: see README "Robot dimensions".
a2: 0.32      # first horizontal link of the shoulder carriage
a3: 0.32      # second horizontal link
a4: 0.12      # offset from joint 4 to the robot shoulder pivot O4
d6: 0.32      # robot upper arm l_rse (26-34 cm), 2 cm longer than the default patient's
a7: 0.26      # robot forearm l_rew (24-30 cm), equal to the default patient's forearm
a8: 0.04      # wrist joint offset
aV1: 0.08     # U-link (fixed V1/V2) to the handle: equal to l_hr so joint 9 is coaxial with the forearm
d9: 0.08      # handle
l_hr: 0.08    # eq. 2: distance between the human arm and the robot arm, along the elbow normal
base_xyz: [0.0, 0.0, 0.0]   # frame 0 (robot base, column axis) = world

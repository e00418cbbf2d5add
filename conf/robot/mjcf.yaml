# A quadruped of one's own from its MJCF file:
#   mppi-run robot=mjcf robot.path=FILE.xml robot.map=MAP.yaml [robot.name=NAME]
# MAP.yaml holds these fields (conf/robot/go2.yaml shows them) for the file: `legs` maps each leg
# (FL, FR, RL, RR) to the file's hip, thigh and calf joints, optionally their actuators, and its
# foot (a site, a geom, or a body and an offset); `trunk` names the floating base; and it gives what a
# file cannot say: stand_height, start_keyframe, initial_nominal, gaits, noise_sigma (and
# servo_gains if the file's actuators are torque motors). Link lengths, limits and gains are read
# from the file; the solver options come from the task and planner presets.
name: mjcf
model: mjcf

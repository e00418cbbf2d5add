# A quadruped of one's own from its MJCF file:
#   mppi-run robot=mjcf robot.path=FILE.xml robot.map=MAP.yaml
# MAP.yaml maps the file onto the legs and gives what a file cannot say; every key it may hold is
# listed, with what each means, in docs/robot-map.md (and mppi_torch/robots/map_keys.py):
# name, path, legs (per leg: joints, actuators, foot: a site, a geom, or a body and an offset), trunk,
# servo_gains, stand_height, start_keyframe, initial_nominal, gaits, noise_sigma. An unknown key is
# refused with the closest valid one. Link lengths, limits and gains are read from the file; the
# solver options come from the task and planner presets.
name: mjcf  # a placeholder: the robot is named by the map's name, else by the MJCF file's stem
model: mjcf

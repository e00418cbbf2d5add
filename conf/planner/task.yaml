# @package _global_
# the task's own planning model (conf/task/*.yaml: the reference's physics), unchanged
planner_preset: task

# MoveIt joint limits of the Universal Robots UR5e (radians, seconds).
#
# Values from Universal Robots' Universal_Robots_ROS2_Description, config/ur5e/joint_limits.yaml
# (which cites the UR5e e-Series User Manual), converted from its degrees: positions +-360 deg
# (the elbow +-180 deg), velocity 180 deg/s, acceleration 180 deg/s^2. UR publishes no
# acceleration limit: the 180 deg/s^2 is the stand-in that file gives MoveIt's time-optimal
# parametrisation. UR publishes no jerk limit either: none is given here (see ur5e.toml).
joint_limits:
  shoulder_pan_joint:
    has_position_limits: true
    min_position: -6.283185307179586
    max_position: 6.283185307179586
    has_velocity_limits: true
    max_velocity: 3.141592653589793
    has_acceleration_limits: true
    max_acceleration: 3.141592653589793
    has_jerk_limits: false
  shoulder_lift_joint:
    has_position_limits: true
    min_position: -6.283185307179586
    max_position: 6.283185307179586
    has_velocity_limits: true
    max_velocity: 3.141592653589793
    has_acceleration_limits: true
    max_acceleration: 3.141592653589793
    has_jerk_limits: false
  elbow_joint:
    has_position_limits: true
    min_position: -3.141592653589793
    max_position: 3.141592653589793
    has_velocity_limits: true
    max_velocity: 3.141592653589793
    has_acceleration_limits: true
    max_acceleration: 3.141592653589793
    has_jerk_limits: false
  wrist_1_joint:
    has_position_limits: true
    min_position: -6.283185307179586
    max_position: 6.283185307179586
    has_velocity_limits: true
    max_velocity: 3.141592653589793
    has_acceleration_limits: true
    max_acceleration: 3.141592653589793
    has_jerk_limits: false
  wrist_2_joint:
    has_position_limits: true
    min_position: -6.283185307179586
    max_position: 6.283185307179586
    has_velocity_limits: true
    max_velocity: 3.141592653589793
    has_acceleration_limits: true
    max_acceleration: 3.141592653589793
    has_jerk_limits: false
  wrist_3_joint:
    has_position_limits: true
    min_position: -6.283185307179586
    max_position: 6.283185307179586
    has_velocity_limits: true
    max_velocity: 3.141592653589793
    has_acceleration_limits: true
    max_acceleration: 3.141592653589793
    has_jerk_limits: false

# sensor_msgs/msg/JointState on controls/winch: either a reel-out speed set point (velocity, m/s)
# or a tether force set point (effort, N); the other field is NaN.
topic: controls/winch
type: sensor_msgs/msg/JointState
message:
  header: {frame_id: ""}
  name: [winch]
  velocity: [2.0]
  effort: [.nan]

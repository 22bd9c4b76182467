"""Pure physics: arrays and dataclasses in, arrays out. No ROS, no YAML, no file paths."""

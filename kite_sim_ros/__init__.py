"""kite_sim_ros: particle-system simulator of a tethered rigid-wing kite (Karadayı 2016) for ROS 2."""
__version__ = "0.1.0"

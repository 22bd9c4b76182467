"""kite_sim_ros: installs with `pip install .` (virtual environment, ROS wheels from PyPI) and with
`colcon build` in a ROS 2 workspace (ament_python)."""
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "kite_sim_ros"


def config_data_files():
    """config/ mirrored under share/kite_sim_ros/config, folder by folder."""
    files = {}
    for path in sorted(Path("config").rglob("*")):
        if path.is_file():
            files.setdefault(str(Path("share", PACKAGE, path.parent)), []).append(str(path))
    return list(files.items())


setup(
    name=PACKAGE,
    version="0.1.0",
    description="Particle-system simulator of a tethered rigid-wing kite for ROS 2",
    license="MIT",
    packages=find_packages(exclude=["test", "test.*"]),
    python_requires=">=3.10",
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        *config_data_files(),
    ],
    # Numerics only: the ROS 2 wheels stay in requirements/ so that an apt ROS install is not
    # shadowed by PyPI copies when this package is built with colcon.
    install_requires=[
        "setuptools",
        "numpy>=1.26",
        "scipy>=1.11",
        "numba>=0.59",
        "pyyaml>=6",
        "assimulo-testing==3.9.0b2",
        "mcap>=1.1",
        "matplotlib>=3.8",
        "tqdm>=4.60",
        "rosbags>=0.11",   # the Typestore API of io/cdr.py
        "foxglove-sdk>=0.30",
        "gymnasium>=1.0",
        "dask>=2024.1",
        "distributed>=2024.1",
        "pyarrow>=15",
    ],
    extras_require={
        "test": ["pytest>=8", "hypothesis>=6", "websockets>=13", "protobuf>=5",
                 "mcap-ros2-support>=0.5"],   # a second reader of our bags
        "aero": ["neuralfoil==0.3.3", "aerosandbox==4.2.10"],
    },
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "kite_describe = kite_sim_ros.cli.describe:main",
            "kite_run = kite_sim_ros.cli.run:main",
            "kite_plot = kite_sim_ros.cli.plot:main",
            "kite_replay = kite_sim_ros.ros.replay:main",
            "kite_bag = kite_sim_ros.cli.bag:main",
            "kite_validate = kite_sim_ros.cli.validate:main",
            "kite_sweep = kite_sim_ros.cli.sweep:main",
            "kite_sim = kite_sim_ros.ros.sim_node:main",
            "kite_pub = kite_sim_ros.ros.pub:main",
            "kite_teleop = kite_sim_ros.ros.teleop_node:main",
            "kite_joy = kite_sim_ros.ros.joy_node:main",
            "kite_keyboard = kite_sim_ros.ros.keyboard_node:main",
            "kite_autopilot = kite_sim_ros.ros.autopilot_node:main",
        ],
    },
)

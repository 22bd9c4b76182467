"""main() of our nodes: init, build the node (a config error is one line and exit code 2), spin
until Ctrl-C or SIGTERM, then close (a node's `close()`, if it has one) and shut down."""
from __future__ import annotations

import sys

import rclpy

from ..io.schema import ConfigError


def init_and_make(prog: str, make_node, argv=None):
    """rclpy.init and the node; None (reported, shut down) when its configuration is wrong."""
    rclpy.init(args=argv if argv is not None else sys.argv)
    try:
        return make_node()
    except (ConfigError, FileNotFoundError) as e:
        print(f"{prog}: {e}", file=sys.stderr)
        rclpy.try_shutdown()
        return None


def spin_node(prog: str, make_node, argv=None) -> int:
    node = init_and_make(prog, make_node, argv)
    if node is None:
        return 2
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():          # a real error; otherwise SIGTERM shut the context mid-publish
            raise
    finally:
        if hasattr(node, "close"):
            node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0

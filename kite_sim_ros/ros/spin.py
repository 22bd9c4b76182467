"""main() of our nodes: init, build the node, spin until Ctrl-C or SIGTERM, then close (a node's
`close()`, if it has one) and shut down. Whatever stops a node from starting (a parameter out
of its bounds, a broken or missing params file, a bag folder that cannot be written) is one line
on stderr and exit code 2 (cli/errors.py)."""
from __future__ import annotations

import sys

import rclpy

from ..cli.errors import EXIT_INPUT, REFUSED, describe
from ..io.kite_files import read_yaml
from ..io.schema import ConfigError


def params_files(args) -> list[str]:
    """The files of `--params-file FILE` among ROS arguments."""
    return [args[k + 1] for k, a in enumerate(args[:-1]) if a == "--params-file"]


def init_and_make(prog: str, make_node, argv=None):
    """rclpy.init and the node; None (reported in one line, shut down) when they cannot start."""
    args = list(argv if argv is not None else sys.argv)
    try:
        for path in params_files(args):        # rcl's own message says less, and not where
            data = read_yaml(path)
            if not isinstance(data, dict):
                raise ConfigError(path, "<top level>", "a params file is a mapping of node names")
        rclpy.init(args=args)
    except REFUSED as e:
        print(f"{prog}: {describe(e)}", file=sys.stderr)
        return None
    except RuntimeError as e:                  # rclpy's RCLError: the ROS arguments
        print(f"{prog}: the ROS arguments: {describe(e)}", file=sys.stderr)
        return None
    try:
        return make_node()
    except REFUSED as e:
        print(f"{prog}: {describe(e)}", file=sys.stderr)
        rclpy.try_shutdown()
        return None
    except KeyboardInterrupt:
        _stopped_while_starting(prog)
    except Exception:
        if rclpy.ok():          # a real error
            raise
        # SIGTERM while the node was built (the model loads or compiles for seconds): rclpy's
        # handler shut the context, and the next call into rcl raised
        _stopped_while_starting(prog)


def _stopped_while_starting(prog: str):
    """A stop asked for before the node ran: one line, and the exit code of a stop (0)."""
    print(f"{prog}: stopped while starting", file=sys.stderr)
    rclpy.try_shutdown()
    raise SystemExit(0)


def spin_node(prog: str, make_node, argv=None) -> int:
    node = init_and_make(prog, make_node, argv)
    if node is None:
        return EXIT_INPUT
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

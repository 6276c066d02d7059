"""Run nodes until SIGINT or SIGTERM, then shut down cleanly with exit code 0.

rclpy's own signal handlers shut the context down on SIGINT and SIGTERM, after which a plain
``rclpy.spin`` raises ``ExternalShutdownException`` (or ``KeyboardInterrupt`` for SIGINT, or a
RuntimeError when the signal lands during a message take).
Every executable of the project goes through :func:`run_nodes`, so that shutdown is handled in
one place: nodes are destroyed (their ``destroy_node`` releases sockets, files and ports), the
context is shut down, and a start-up configuration error (:class:`ParameterError`) becomes one
clear line and exit code 2 instead of a traceback, a system that cannot be reached
(ConnectionError) one line and exit code 1. Every node it runs beats a heartbeat on
/diagnostics (:mod:`cyborg_common.ros.heartbeat`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node

from ..cli import EXIT_FAILED, EXIT_OK, EXIT_USAGE
from ..config import ConfigError
from .heartbeat import start_heartbeat

SHUTDOWN_GRACE = 1.0  # s a signal's shutdown may trail an error it caused


def run_nodes(
    make_nodes: Callable[[], Sequence[Node] | Node], args: list[str] | None = None, threads: int = 1
) -> int:
    """Create the nodes, spin them on one executor, and return the process exit code."""
    rclpy.init(args=args)
    nodes: list[Node] = []
    executor = (
        SingleThreadedExecutor() if threads <= 1 else MultiThreadedExecutor(num_threads=threads)
    )
    code = EXIT_OK
    try:
        made = make_nodes()
        nodes = [made] if isinstance(made, Node) else list(made)
        for node in nodes:
            start_heartbeat(node)
            executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as exc:  # ParameterError and the cores' ConfigError
        print(f"[{_exe_name()}] bad parameters: {exc}", file=sys.stderr)
        code = EXIT_USAGE
    except ConnectionError as exc:  # a system it serves cannot be reached, or went away
        print(f"[{_exe_name()}] {exc}", file=sys.stderr)
        code = EXIT_FAILED
    except Exception:
        # A signal that shuts the context down while the executor takes a message makes rclpy
        # raise a RuntimeError from the take instead of ExternalShutdownException (seen under
        # load; ros/joint_state_publisher#117): after a shutdown that is a clean stop too. rclpy
        # shuts the context down from its own signal thread, so the error can come first.
        if not _shut_down_within(SHUTDOWN_GRACE):
            raise
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
    return code


def _shut_down_within(timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while rclpy.ok():
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.01)
    return True


def main_for(make_nodes: Callable[[], Sequence[Node] | Node], threads: int = 1) -> None:
    """Body of a console-script ``main()``: run and exit with the runner's code."""
    sys.exit(run_nodes(make_nodes, args=sys.argv, threads=threads))


def _exe_name() -> str:
    return sys.argv[0].rsplit("/", 1)[-1] if sys.argv else "node"

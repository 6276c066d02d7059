"""Test harness for real ROS 2 node processes, over the product's own launcher.

- :class:`Graph` is :class:`swarm_experiment.processes.ProcessGraph` with the tests' ways to start
  things: every process in its own session, stopped at the end of the test (SIGINT, then SIGKILL)
  whatever its outcome, one log file each.
- The test run has its own ``ROS_DOMAIN_ID`` and localhost-only discovery (set in conftest
  before rclpy is imported anywhere), inherited by every child.
- :class:`Probe` is an rclpy node in the test process, on its own context and executor thread,
  to publish into the graph and wait for what comes out. Waits poll a condition with a
  deadline; nothing sleeps a fixed time.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.task import Future

from swarm_experiment.processes import NodeProcess, ProcessGraph, wait_until

from . import ROOT

__all__ = [
    "ROOT",
    "ROS2_RUN",
    "Graph",
    "NodeProcess",
    "Probe",
    "dry_run_radio",
    "radio_params",
    "wait_until",
]

ROS2_RUN = ROOT / "scripts" / "ros2_run.sh"
STOP_TIMEOUT = 10.0  # s a test's node may take to exit on SIGINT


ASK_AGAIN_S = 5.0  # s before a service request is asked again (:func:`answer`)


def answer(request: Callable[[], Future], what: str, timeout: float = 20.0) -> Any:
    """The answer to ``request()`` (a service call), asked again each :data:`ASK_AGAIN_S` s
    until one comes, for at most ``timeout`` s: a service can be available before it has matched
    the client's reader of its answers, and Fast DDS then drops the answer ("failed to send
    response (timeout)", seen on a fresh clone). Only for requests that may be asked twice."""
    deadline = time.monotonic() + timeout
    while True:
        future = request()
        try:
            wait_until(future.done, min(ASK_AGAIN_S, max(deadline - time.monotonic(), 0.1)), what)
            return future.result()
        except TimeoutError:
            if time.monotonic() > deadline:
                raise


def radio_params(directory: Path, **params: Any) -> Path:
    """A radio parameter file, as real_run takes one, with ``params`` (nested as in config/)."""
    path = directory / "radio.yaml"
    path.write_text(yaml.safe_dump({"backpack_radio": {"ros__parameters": params}}))
    return path


def dry_run_radio(directory: Path, **safety: float) -> Path:
    """A radio parameter file for no backpacks (``transport: dry_run``) and the ``safety``
    limits given."""
    return radio_params(directory, transport="dry_run", **({"safety": safety} if safety else {}))


class Graph(ProcessGraph):
    """Starts node processes for one test and guarantees they are all gone after it."""

    def __init__(self, log_dir: Path):
        super().__init__(log_dir, grace=STOP_TIMEOUT)

    def run(self, pkg: str, exe: str, *args: str, env: dict[str, str] | None = None) -> NodeProcess:
        """``scripts/ros2_run.sh pkg exe args...``, as a user starts nodes."""
        return self.start_command(
            ["bash", str(ROS2_RUN), pkg, exe, *args], self._label(f"{pkg}.{exe}"), env, ROOT
        )

    def run_python(
        self, script: Path, *args: str, env: dict[str, str] | None = None
    ) -> NodeProcess:
        """A test fixture node that is not an installed executable."""
        return self.start_command(
            ["python", str(script), *args], self._label(script.stem), env, ROOT
        )

    def _label(self, name: str) -> str:
        return f"{len(self.processes):02d}_{name}"

    def stop_all(self) -> None:
        self.stop()

    def logs(self) -> str:
        return "\n".join(f"--- {p.argv}\n{p.output()[-4000:]}" for p in self.processes)


class Probe:
    """An rclpy node inside the test process, spinning on its own thread and context."""

    def __init__(self, name: str = "test_probe"):
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._lock = threading.Lock()
        self.received: dict[str, list[Any]] = {}
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # context shut down under us at the end of a test
                if self.context.ok():
                    raise
                return

    def subscribe(self, topic: str, msg_type: type, qos: QoSProfile | int = 10) -> list[Any]:
        """Collect every message on ``topic``; returns the (live) list it fills."""
        bucket = self.received.setdefault(topic, [])

        def on_msg(msg: Any) -> None:
            with self._lock:
                bucket.append(msg)

        self.node.create_subscription(msg_type, topic, on_msg, qos)
        return bucket

    def publisher(self, topic: str, msg_type: type, qos: QoSProfile | int = 10):
        return self.node.create_publisher(msg_type, topic, qos)

    def wait_for_messages(self, topic: str, count: int = 1, timeout: float = 20.0) -> list[Any]:
        bucket = self.received[topic]
        wait_until(
            lambda: len(bucket) >= count,
            timeout,
            f"{count} messages on {topic} (got {len(bucket)})",
        )
        with self._lock:
            return list(bucket)

    def wait_for_publishers(self, topic: str, count: int = 1, timeout: float = 20.0) -> None:
        wait_until(
            lambda: self.node.count_publishers(topic) >= count,
            timeout,
            f"{count} publishers on {topic}",
        )

    def wait_for_subscribers(self, topic: str, count: int = 1, timeout: float = 20.0) -> None:
        wait_until(
            lambda: self.node.count_subscribers(topic) >= count,
            timeout,
            f"{count} subscribers on {topic}",
        )

    def close(self) -> None:
        self.node.destroy_node()
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5)

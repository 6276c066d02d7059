"""The graph as node processes: started through ``ros2 run`` (or its ament-index lookup), each in
its own session with one log file, stopped in reverse start order.

Stopping is SIGINT to the process group (every node exits cleanly on it), then SIGKILL after a
grace period, naming the node that needed it; one by one, so the recorder (started first)
closes its bag last, on a quiet machine. A :class:`ProcessGraph` is a context manager: whatever
ends the block (an error, Ctrl-C, SIGTERM through :func:`stop_on_signals`), no child outlives
it.

Supervision (:meth:`ProcessGraph.supervise`): a node that exits while the graph runs is restarted
with the same arguments, at most ``max_restarts`` times, each restart said on stderr and logged to
its own file; a node that is not restartable, or exits once more, ends the supervision and calls
its ``on_failure``, so the run stops instead of going on without it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from types import FrameType
from typing import Any

from backpack_radio.driver import LINK_UP_LOG, TRANSPORT_ERROR_LOG
from cyborg_common.ros2_run import command

from .graph import NodeSpec

__all__ = [
    "RADIO_TIMEOUT",
    "GraphError",
    "NodeProcess",
    "ProcessGraph",
    "default_run_dir",
    "stop_on_signals",
    "wait_for_radio_link",
    "wait_until",
]

STOP_GRACE = 20.0  # s a node may take to exit after SIGINT before it is killed
READY_TIMEOUT = 30.0  # s a node may take to say it is up
MAX_RESTARTS = 3  # restarts of one node before the supervisor gives up on the run
SUPERVISION_PERIOD = 0.2  # s between the supervisor's looks at the processes


class GraphError(RuntimeError):
    """A node did not start, or exited before it was up."""


def wait_until(condition: Callable[[], Any], timeout: float, what: str, poll: float = 0.02) -> Any:
    """The first truthy value of ``condition()``; TimeoutError naming ``what`` after ``timeout``
    s."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout:.1f} s waiting for {what}")
        time.sleep(poll)


class NodeProcess:
    """One child process in its own session; its stdout and stderr go to ``log_path``."""

    def __init__(
        self,
        argv: Sequence[str],
        log_path: Path,
        label: str,
        env: dict[str, str] | None = None,
        cwd: Path | None = None,
    ):
        self.argv, self.log_path, self.label = list(argv), log_path, label
        self.killed = False
        self.stopping = False  # stop() was called: its exit is expected
        # the node's log, open while it runs (closed by stop(), so no context manager here)
        self._log = open(log_path, "wb")  # noqa: SIM115
        self.popen = subprocess.Popen(
            self.argv,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            cwd=cwd,
            start_new_session=True,
        )

    @property
    def pid(self) -> int:
        """The child's process id (its process group's too)."""
        return self.popen.pid

    @property
    def running(self) -> bool:
        """Whether it has not exited yet."""
        return self.popen.poll() is None

    def output(self) -> str:
        """Everything it printed so far."""
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors="replace")

    def wait_for_output(self, text: str, timeout: float = READY_TIMEOUT) -> None:
        """Return once ``text`` is in its output; GraphError if it exits first or time runs out."""
        try:
            wait_until(
                lambda: text in self.output() or not self.running,
                timeout,
                f"{text!r} from {self.label}",
            )
        except TimeoutError as exc:
            raise GraphError(
                f"{self.label} did not start within {timeout:g} s; its log:\n{self.tail()}"
            ) from exc
        if text not in self.output():
            raise GraphError(
                f"{self.label} exited ({self.popen.returncode}) before it was up; its "
                f"log:\n{self.tail()}"
            )

    def tail(self, lines: int = 20) -> str:
        """The last ``lines`` lines of its output."""
        return "\n".join(self.output().splitlines()[-lines:])

    def signal(self, sig: int) -> None:
        """Send ``sig`` to its whole process group (``ros2 run`` forks the node)."""
        with suppress(ProcessLookupError):
            os.killpg(self.popen.pid, sig)

    def wait(self, timeout: float) -> int:
        """Its exit code once it exits (subprocess.TimeoutExpired after ``timeout`` s)."""
        return self.popen.wait(timeout=timeout)

    def stop(self, timeout: float = STOP_GRACE) -> int:
        """SIGINT, then SIGKILL after ``timeout`` s (``killed`` then says so); the exit code.
        Stopping a stopped process only returns its code.
        """
        self.stopping = True
        if self._log.closed:
            return self.popen.returncode
        if self.running:
            self.signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.killed = True
                self.signal(signal.SIGKILL)
                self.popen.wait(timeout=5)
        self.signal(
            signal.SIGKILL
        )  # children that outlived the leader (e.g. under a real `ros2 run`)
        if not self._log.closed:
            self._log.close()
        return self.popen.returncode


class ProcessGraph:
    """Starts node processes, logs each to ``log_dir/<name>.log``, and stops them all at the end."""

    def __init__(self, log_dir: Path, env: dict[str, str] | None = None, grace: float = STOP_GRACE):
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.env = {**os.environ, **(env or {})}
        self.grace = grace
        self.processes: list[NodeProcess] = []
        self.specs: dict[str, NodeSpec] = {}  # label -> the node a process runs
        self.restarts: dict[str, int] = {}  # node name -> times restarted
        self.supervision_failed: str | None = None  # why the supervisor gave up, once it did
        self._supervising = threading.Event()
        self._supervisor: threading.Thread | None = None

    def start(self, spec: NodeSpec, label: str | None = None) -> NodeProcess:
        """Start one node of the graph as ``ros2 run`` would."""
        label = label or spec.name
        proc = self.start_command(command(spec.package, spec.executable, spec.argv()), label)
        self.specs[label] = spec
        return proc

    def start_command(
        self,
        argv: Sequence[str],
        label: str,
        env: dict[str, str] | None = None,
        cwd: Path | None = None,
    ) -> NodeProcess:
        """Any command, logged and stopped like the nodes (``env`` adds to the graph's)."""
        proc = NodeProcess(
            argv, self.log_dir / f"{label}.log", label, {**self.env, **(env or {})}, cwd
        )
        self.processes.append(proc)
        return proc

    def start_all(
        self, specs: Sequence[NodeSpec], timeout: float = READY_TIMEOUT
    ) -> list[NodeProcess]:
        """Start every node, then wait until each says it is up."""
        started = [self.start(spec) for spec in specs]
        for spec, proc in zip(specs, started, strict=True):
            if spec.ready:
                proc.wait_for_output(spec.ready, timeout)
        return started

    def supervise(
        self,
        max_restarts: int = MAX_RESTARTS,
        on_failure: Callable[[str], None] | None = None,
        period: float = SUPERVISION_PERIOD,
    ) -> None:
        """Watch the nodes from a thread until :meth:`stop` (see the module docstring);
        ``on_failure`` gets the reason when the supervisor gives up."""

        def watch() -> None:
            while self._supervising.wait(period) is False:
                reason = self._look(max_restarts)
                if reason:
                    self.supervision_failed = reason
                    print(f"supervisor: {reason}", file=sys.stderr, flush=True)
                    if on_failure is not None:
                        on_failure(reason)
                    return

        self._supervisor = threading.Thread(target=watch, name="supervisor", daemon=True)
        self._supervisor.start()

    def _look(self, max_restarts: int) -> str | None:
        """Restart the nodes that exited; why supervision cannot go on, if it cannot. (Only the
        supervisor's thread changes ``processes`` while it runs; :meth:`stop` joins it first.)"""
        for i, proc in enumerate(self.processes):
            spec = self.specs.get(proc.label)
            if spec is None or proc.running or proc.stopping:
                continue
            code = proc.popen.returncode
            done = self.restarts.get(spec.name, 0)
            if not spec.restartable:
                return f"{spec.name} exited ({code}) and cannot be restarted"
            if done >= max_restarts:
                return f"{spec.name} exited ({code}) after {done} restarts; giving up"
            proc.stop()  # close its log
            self.restarts[spec.name] = done + 1
            fresh = self.start(spec, f"{spec.name}.restart{done + 1}")
            self.processes.remove(fresh)
            self.processes[i] = fresh  # in its place: the stop order stays the start order
            print(
                f"supervisor: {spec.name} exited ({code}); restarted ({done + 1} of "
                f"{max_restarts}), log {fresh.log_path}",
                file=sys.stderr,
                flush=True,
            )
        return None

    def stop(self) -> list[str]:
        """Stop every process in reverse start order; the labels of those that had to be killed.

        Ctrl-C (or SIGTERM) while stopping does not cut the stop short, which would leave the nodes
        not yet stopped running on their own: the first says what is left, the next kills it.
        """
        self._supervising.set()
        if self._supervisor is not None and self._supervisor is not threading.current_thread():
            self._supervisor.join()
        killed_before = {proc.label for proc in self.processes if proc.killed}
        with self._interrupts_held() as forced:
            for proc in reversed(self.processes):
                proc.stop(self.grace)
        killed = [
            proc.label
            for proc in reversed(self.processes)
            if proc.killed and proc.label not in killed_before
        ]
        for label in killed:
            print(
                f"{label} did not stop within {self.grace:g} s of SIGINT; killed", file=sys.stderr
            )
        return killed + forced

    @contextmanager
    def _interrupts_held(self) -> Iterator[list[str]]:
        """SIGINT and SIGTERM answered as :meth:`stop` says while it runs (in the main thread:
        signals reach no other); the labels of the processes an interrupt killed."""
        forced: list[str] = []
        if threading.current_thread() is not threading.main_thread():
            yield forced
            return
        interrupts = 0

        def on_interrupt(_signum: int, _frame: FrameType | None) -> None:
            nonlocal interrupts
            interrupts += 1
            left = [p for p in self.processes if p.running]
            if interrupts == 1:
                print(
                    f"stopping {len(left)} more process(es), each given {self.grace:g} s to exit; "
                    "interrupt again to kill them now (a killed recorder's bag then needs "
                    "`swarm_bag reindex`)",
                    file=sys.stderr,
                    flush=True,
                )
                return
            for proc in left:
                proc.signal(signal.SIGKILL)
            forced.extend(p.label for p in left)
            print(f"killed: {', '.join(p.label for p in left)}", file=sys.stderr, flush=True)

        held = {sig: signal.signal(sig, on_interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield forced
        finally:
            for sig, handler in held.items():
                signal.signal(sig, handler)

    def __enter__(self) -> ProcessGraph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


RADIO_TIMEOUT = 5.0  # s the base station has to answer the radio before a run goes on


def wait_for_radio_link(radio: NodeProcess, timeout: float = RADIO_TIMEOUT) -> None:
    """Return once the radio node says its base station answered; GraphError saying why not
    (its last transport error, or none answering) when it has not within ``timeout`` s, or it
    exited: no run goes on without its radio."""
    try:
        radio.wait_for_output(LINK_UP_LOG, timeout)
    except GraphError:
        errors = [
            line.split(TRANSPORT_ERROR_LOG, 1)[1].strip()
            for line in radio.output().splitlines()
            if TRANSPORT_ERROR_LOG in line
        ]
        why = errors[-1] if errors else "its transport opened, but no base station answered"
        raise GraphError(
            f"{radio.label}: no radio link within {timeout:g} s: {why}"
            + ("" if radio.running else f" (it exited, {radio.popen.returncode})")
        ) from None


def default_run_dir(label: str) -> Path:
    """Where a run goes unless told: ``runs/<time>-<label>`` in the workspace (``CYBORG_WS``, set by
    scripts/env.sh), or in the current directory."""
    return (
        Path(os.environ.get("CYBORG_WS", "."))
        / "runs"
        / f"{time.strftime('%Y%m%d-%H%M%S')}-{label}"
    )


def stop_on_signals() -> None:
    """Make SIGINT and SIGTERM end the program as Ctrl-C does, so every ``with ProcessGraph``
    block stops its nodes. SIGINT gets Python's own handler back even where the program was
    started with it ignored (a non-interactive shell starts a job run with ``&`` that way, and
    Python then keeps it ignored): such a run could not be interrupted, and the nodes it starts
    would inherit it ignored, where now they start with the default."""

    def handler(signum: int, _frame: FrameType | None) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, handler)

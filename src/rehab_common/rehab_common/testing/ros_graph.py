"""Test support: real node processes on an isolated DDS domain, and a probe node to talk to them.

Used by the process-level tests of every package (tier (b) and (c) of the style guide).
"""
from __future__ import annotations

from contextlib import contextmanager
import os
from pathlib import Path
import random
import signal
import subprocess
import time
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from rehab_common.ros.qos import DIAGNOSTICS_QOS


def isolated_domain() -> str:
    """A ROS_DOMAIN_ID of our own for one test module (1..232, avoiding 0 and the user's)."""
    return str(random.Random(os.getpid() ^ time.monotonic_ns()).randint(1, 232))


def executable(package: str, name: str) -> str:
    """Path of an installed executable, where `ros2 run` finds it."""
    ws = Path(os.environ.get('REHAB_WS', Path(__file__).resolve().parents[4] / 'ros_ws'))
    path = ws / 'install' / package / 'lib' / package / name
    if not path.is_file():
        raise FileNotFoundError(f'{path} missing: run scripts/setup')
    return str(path)


class NodeProcesses:
    """Start node executables with `--ros-args` and stop every one of them at the end."""

    def __init__(self, domain: str, log_dir: Path) -> None:
        self.env = dict(os.environ, ROS_DOMAIN_ID=domain, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        self.log_dir = log_dir
        self.procs: List[subprocess.Popen] = []

    def start(self, package: str, name: str, params: Optional[Dict[str, object]] = None,
              node_name: Optional[str] = None) -> subprocess.Popen:
        args = [executable(package, name), '--ros-args']
        if node_name:
            args += ['-r', f'__node:={node_name}']
        for key, value in (params or {}).items():
            text = str(value).lower() if isinstance(value, bool) else str(value)
            args += ['-p', f'{key}:={text}']
        log = open(self.log_dir / f'{node_name or name}.log', 'wb')
        proc = subprocess.Popen(args, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        log.close()
        self.procs.append(proc)
        return proc

    def stop(self) -> None:
        for proc in self.procs:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in self.procs:
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


class Probe:
    """An rclpy node in the test process, on the test's domain."""

    def __init__(self, domain: str, name: str = 'test_probe') -> None:
        os.environ['ROS_DOMAIN_ID'] = domain
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.diagnostics: Dict[str, Dict[str, str]] = {}
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, DIAGNOSTICS_QOS)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            self.diagnostics[status.name] = {kv.key: kv.value for kv in status.values}
            self.diagnostics[status.name]['_message'] = status.message

    def spin_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return condition()

    def wait_for_node(self, name: str, timeout_s: float = 20.0) -> bool:
        return self.spin_until(lambda: name in self.node.get_node_names(), timeout_s)

    def set_parameters(self, node: str, params: Sequence[Parameter], timeout_s: float = 10.0):
        """Set parameters over the node's real parameter service; returns the results."""
        client = self.node.create_client(SetParameters, f'/{node}/set_parameters')
        try:
            assert client.wait_for_service(timeout_sec=timeout_s), f'/{node}/set_parameters missing'
            future = client.call_async(SetParameters.Request(parameters=[p.to_parameter_msg() for p in params]))
            assert self.spin_until(future.done, timeout_s), 'set_parameters did not answer'
            return future.result().results
        finally:
            self.node.destroy_client(client)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@contextmanager
def node_graph(log_dir: Path) -> Iterator[Tuple['NodeProcesses', 'Probe']]:
    """An isolated domain with its NodeProcesses and a Probe; both stopped on exit, also when
    the set-up inside the block fails."""
    domain = isolated_domain()
    procs = NodeProcesses(domain, log_dir)
    probe = Probe(domain)
    try:
        yield procs, probe
    finally:
        probe.close()
        procs.stop()

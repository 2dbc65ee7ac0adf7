"""Start and stop the nodes of a graph as separate processes, the way `ros2 run` would."""
from __future__ import annotations

import ctypes
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional

import yaml


def executable_path(package: str, executable: str) -> Path:
    """install/<pkg>/lib/<pkg>/<exe>, where `ros2 run` looks (the colcon install space)."""
    ws = Path(os.environ.get('REHAB_WS', Path(__file__).resolve().parents[3] / 'ros_ws'))
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [str(ws / 'install' / package)]:
        candidate = Path(prefix) / 'lib' / package / executable
        if prefix and candidate.is_file():
            return candidate
    raise FileNotFoundError(f'no executable {executable!r} in package {package!r} (run scripts/setup)')


def _die_with_parent() -> None:
    """In the child: get SIGTERM when the runner dies, so no node outlives a crashed runner (Linux)."""
    if sys.platform.startswith('linux'):
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


class NodeProcess:
    """One node process with its parameters file and log."""

    def __init__(self, package: str, executable: str, name: str, parameters: Dict[str, Any],
                 workdir: Path) -> None:
        self.name = name
        self.log_path = workdir / 'logs' / f'{name}.log'
        params_path = workdir / 'params' / f'{name}.yaml'
        params_path.parent.mkdir(parents=True, exist_ok=True)
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        params_path.write_text(yaml.safe_dump({name: {'ros__parameters': parameters}}, sort_keys=True))
        self.command = [str(executable_path(package, executable)), '--ros-args',
                        '-r', f'__node:={name}', '--params-file', str(params_path)]
        self.process: Optional[subprocess.Popen] = None

    def start(self) -> None:
        """Launch in its own process group so Ctrl-C on the runner is forwarded deliberately."""
        log = open(self.log_path, 'wb')
        self.process = subprocess.Popen(self.command, stdout=log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True,
                                        preexec_fn=_die_with_parent)
        log.close()

    def alive(self) -> bool:
        """True while the process runs."""
        return self.process is not None and self.process.poll() is None

    def interrupt(self) -> None:
        """SIGINT: the node finishes its work (the recorder closes its bag) and exits."""
        if self.alive():
            self.process.send_signal(signal.SIGINT)

    def wait(self, timeout_s: float) -> Optional[int]:
        """Wait for exit; SIGKILL after the timeout. Returns the exit code."""
        if self.process is None:
            return None
        try:
            return self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            return self.process.wait()

    def log_tail(self, lines: int = 15) -> str:
        """The last lines of the node's log."""
        try:
            return '\n'.join(self.log_path.read_text(errors='replace').splitlines()[-lines:])
        except OSError:
            return ''


def stop_all(groups: List[List[NodeProcess]], timeout_s: float = 10.0) -> None:
    """Interrupt each group in turn and wait for it, so producers stop before the recorder."""
    for group in groups:
        for proc in group:
            proc.interrupt()
        deadline = time.monotonic() + timeout_s
        for proc in group:
            proc.wait(max(0.1, deadline - time.monotonic()))

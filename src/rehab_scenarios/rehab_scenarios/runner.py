"""`scripts/scenario NAME [--duration S] [--set NODE:PARAM=VALUE]... [--out DIR] [--realtime]`.

Starts the scenario's nodes and a session_recorder as separate processes (sim time, lockstep by
default), starts the simulator once the recorder subscribes to every topic, stops everything
cleanly after `duration` simulated seconds (or on Ctrl-C), then writes metrics.json and plots.
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional

import rclpy
from rclpy.signals import SignalHandlerOptions

from rehab_scenarios.overrides import OverrideError, merged_parameters, parse_overrides
from rehab_scenarios.processes import NodeProcess, stop_all
from rehab_scenarios.scenario_types import Scenario
from rehab_scenarios.scenarios import SCENARIOS
from rehab_sim.nodes.stepping import WAITING

RECORDER = 'session_recorder'
READY_TIMEOUT_S = 60.0


def git_commit(root: Path) -> str:
    """The commit of the checkout at `root`, or "unknown"."""
    try:
        return subprocess.run(['git', '-C', str(root), 'rev-parse', 'HEAD'], capture_output=True,
                              text=True, timeout=5).stdout.strip() or 'unknown'
    except (OSError, subprocess.SubprocessError):
        return 'unknown'


def default_out_dir(name: str) -> Path:
    """bags/NAME-DATE-TIME under the project root."""
    root = Path(os.environ.get('REHAB_ROOT', Path.cwd()))
    stamp = dt.datetime.now().strftime('%Y%m%d-%H%M%S')
    return root / 'bags' / f'{name}-{stamp}'


class ScenarioRun:
    """One execution of a scenario into an output folder."""

    def __init__(self, scenario: Scenario, parameters: Dict[str, Dict[str, Any]], out: Path,
                 duration_s: float, lockstep: bool) -> None:
        self.scenario = scenario
        self.out = out
        self.duration_s = duration_s
        self.parameters = parameters
        sim = parameters[scenario.simulator]
        sim.update({'lockstep': lockstep, 'end_time_s': duration_s, 'start_on_request': True})
        for name, params in parameters.items():
            params['use_sim_time'] = name != scenario.simulator  # the simulator is the clock
        self.nodes = [NodeProcess(n.package, n.executable, n.name, parameters[n.name], out)
                      for n in scenario.nodes]
        metadata = {'scenario': scenario.name, 'duration_s': duration_s, 'lockstep': lockstep,
                    'git_commit': git_commit(Path(__file__).resolve().parents[3]),
                    'start_wall_time': dt.datetime.now(dt.timezone.utc).isoformat(),
                    'node_parameters': parameters}
        self.recorder = NodeProcess('rehab_session', 'session_recorder', RECORDER, {
            'output_dir': str(out / 'bag'), 'scenario_name': scenario.name,
            'session_metadata': json.dumps(metadata), 'use_sim_time': True}, out)
        self.wall_s = 0.0

    def execute(self) -> int:
        """Run the graph; return 0 on success, 1 on failure, 130 on Ctrl-C."""
        self.out.mkdir(parents=True, exist_ok=True)
        # Ctrl-C must reach this code as KeyboardInterrupt with rclpy still usable, so the nodes
        # are stopped in order and the recorder closes its bag: no rclpy signal handler here.
        rclpy.init(args=None, signal_handler_options=SignalHandlerOptions.NO)
        from rehab_scenarios.graph import GraphWatcher  # after init: it creates a node
        watcher = GraphWatcher(self.scenario.simulator)
        code = 0
        try:
            self.recorder.start()
            for node in self.nodes:
                node.start()
            error = self._wait_ready(watcher) or self._run(watcher)
            if error:
                print(f'scenario {self.scenario.name}: {error}', file=sys.stderr)
                code = 1
        except KeyboardInterrupt:
            print('interrupted: stopping nodes and closing the bag', file=sys.stderr)
            code = 130
        finally:
            watcher.spin_for(0.3)  # let in-flight messages reach the recorder
            stop_all([self.nodes, [self.recorder]])
            watcher.destroy_node()
            rclpy.try_shutdown()
        return code

    def _dead(self) -> Optional[str]:
        for proc in self.nodes + [self.recorder]:
            if not proc.alive():
                return f'node {proc.name} exited early (code {proc.process.returncode}):\n{proc.log_tail()}'
        return None

    def _wait_ready(self, watcher) -> Optional[str]:
        names = {n.name for n in self.nodes} | {RECORDER}
        end = time.monotonic() + READY_TIMEOUT_S
        while time.monotonic() < end:
            watcher.spin_for(0.2)
            dead = self._dead()
            if dead:
                return dead
            deaf = watcher.not_listening(self.scenario.simulator, names - {self.scenario.simulator, RECORDER})
            if names <= watcher.node_names() and not watcher.recorder_missing(RECORDER, names) and not deaf:
                watcher.spin_for(0.5)  # discovery settles on both sides
                return self._start_simulator(watcher, end)
        return f'graph not ready after {READY_TIMEOUT_S:.0f} s: waiting for nodes ' \
               f'{sorted(names - watcher.node_names())}, recorder topics ' \
               f'{sorted(watcher.recorder_missing(RECORDER, names))}, subscribers to the simulator ' \
               f'{sorted(deaf)}'

    def _start_simulator(self, watcher, end: float) -> Optional[str]:
        """Call ~/start until the simulator accepts: it refuses while subscribers are matching."""
        while True:
            error = watcher.call_trigger(f'/{self.scenario.simulator}/start', 10.0)
            if not error or WAITING not in error or time.monotonic() > end:
                return error or None
            watcher.spin_for(0.2)

    def _run(self, watcher) -> Optional[str]:
        start = time.monotonic()
        last_progress, last_time = start, -1.0
        while not watcher.sim_finished:
            watcher.spin_for(0.1)
            dead = self._dead()
            if dead:
                return dead
            if watcher.sim_time_s > last_time:
                last_progress, last_time = time.monotonic(), watcher.sim_time_s
            elif time.monotonic() - last_progress > 30.0:
                return f'simulated time stuck at {watcher.sim_time_s:.3f} s for 30 s'
        self.wall_s = time.monotonic() - start
        return None


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """The command line of scripts/scenario."""
    parser = argparse.ArgumentParser(prog='scripts/scenario', description=__doc__.split('\n\n')[0])
    parser.add_argument('name', help=f"scenario: {', '.join(SCENARIOS)}")
    parser.add_argument('--duration', type=float, help='simulated seconds (default: the scenario\'s)')
    parser.add_argument('--set', action='append', default=[], metavar='NODE:PARAM=VALUE')
    parser.add_argument('--out', type=Path, help='output folder (default: bags/NAME-DATE-TIME)')
    parser.add_argument('--realtime', action='store_true', help='pace to the wall clock, no lockstep')
    return parser.parse_args(argv)


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point (`ros2 run` executable)."""
    args = parse_args(argv)
    scenario = SCENARIOS.get(args.name)
    if scenario is None:
        print(f"scripts/scenario: unknown scenario {args.name!r} (known: {', '.join(SCENARIOS)})",
              file=sys.stderr)
        return 2
    duration = args.duration if args.duration is not None else scenario.duration_s
    if not duration > 0:
        print(f'scripts/scenario: --duration must be > 0, got {duration}', file=sys.stderr)
        return 2
    try:
        parameters = merged_parameters(scenario, parse_overrides(args.set, scenario))
    except OverrideError as err:
        print(f'scripts/scenario: {err}', file=sys.stderr)
        return 2
    out = (args.out or default_out_dir(scenario.name)).resolve()
    if (out / 'bag').exists():
        print(f'scripts/scenario: {out / "bag"} exists already; choose another --out', file=sys.stderr)
        return 2
    run = ScenarioRun(scenario, parameters, out, duration, lockstep=not args.realtime)
    code = run.execute()
    if code == 0 or (out / 'bag').exists():
        from rehab_scenarios.report import write_report
        code = write_report(scenario, out, run.wall_s) or code
    return code


if __name__ == '__main__':
    sys.exit(main())

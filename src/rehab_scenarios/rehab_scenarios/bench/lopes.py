"""`scripts/bench lopes`: lockstep real-time factor and state-to-command latency of the LOPES graph.

Runs the lopes_zero_torque scenario (lopes_sim with the walking wearer, sea_torque_controller,
joint_impedance in zero-torque mode, session_recorder; 1 kHz lockstep) for BENCH_DURATION_S
simulated seconds (default 10), once per executor (LeanExecutor, then rclpy's
SingleThreadedExecutor), and writes the section 'lopes' of docs/benchmarks.md from the
simulator's diagnostics (real_time_factor, latency_median_ms, latency_p99_ms: wall time from
publishing a state to receiving the command that answers it) and the core step costs.
"""
from __future__ import annotations

import os
import sys
from typing import Dict

import numpy as np

from rehab_scenarios.bench.report import executor_runs, executor_table, machine_line, median_call_us, write_section

SCENARIO = 'lopes_zero_torque'


def core_costs_us() -> Dict[str, float]:
    """Median wall cost of one call of each LOPES core, µs (no ROS)."""
    from rehab_control.core.sea_controller import SeaTorqueController, lopes_controller_config
    from rehab_description import urdf_path
    from rehab_sim.core.lopes_command import off_command
    from rehab_sim.core.lopes_sim_config import LopesSimConfig
    from rehab_sim.core.lopes_simulator import LopesSimulator
    sim = LopesSimulator(LopesSimConfig(), urdf_path(), seed=1)
    command = off_command(8)
    ctl = SeaTorqueController(lopes_controller_config(), 8)
    n = 8
    zeros, modes = np.zeros(n), np.zeros(n, dtype=int)
    calls = {'lopes_sim step (MuJoCo + 8 SEAs + wearer)': lambda: sim.step(command, 1),
             'sea_torque_controller step': lambda: ctl.step(1e-3, zeros, zeros, zeros, modes)}
    return median_call_us(calls, number=100, repeat=10)


def main() -> int:
    """Run, write the 'lopes' section of docs/benchmarks.md, print it."""
    env = dict(os.environ, ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', '78'))
    duration = float(os.environ.get('BENCH_DURATION_S', '10'))
    runs = executor_runs(SCENARIO, env, duration)
    costs = core_costs_us()
    lines = [
        machine_line(),
        '',
        f'Lockstep LOPES graph at 1 kHz, four processes (lopes_sim with the walking wearer, '
        f'sea_torque_controller, joint_impedance in zero-torque mode, session_recorder; scenario '
        f'`{SCENARIO}`), {duration:g} s simulated, one run per executor, one after the other:',
        '',
        *executor_table(runs),
        '',
        'Core step costs (same machine, same session):',
        '',
        '| piece | median |', '|---|---|',
        *[f'| {name} | {us:.1f} µs |' for name, us in costs.items()],
        '',
        'Per tick the controller handles three messages (/joint_states, /lopes/sea_state, '
        '/lopes/torque_reference) and the simulator publishes six topics, so the rclpy executor and '
        'DDS cost per callback and publish dominates, as in the knee_assist benchmark.',
    ]
    write_section('lopes', '\n'.join(lines))
    print('\n'.join(lines))
    return 0


if __name__ == '__main__':
    sys.exit(main())

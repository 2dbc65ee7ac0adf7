"""`scripts/bench knee_assist`: lockstep real-time factor and command latency of the knee graph,
with the breakdown that explains them (core step costs, one DDS hop, one publish)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from typing import Dict

from rehab_scenarios.bench.dispatch import dispatch_cost_us
from rehab_scenarios.bench.report import executor_runs, executor_table, machine_line, median_call_us, write_section


def core_costs_us() -> Dict[str, float]:
    """Median wall cost of one call of each core, µs (no ROS)."""
    from rehab_control.core.knee_assistance import KneeAssistance
    from rehab_control.core.knee_assistance_config import KneeAssistanceConfig
    from rehab_estimation.core.movement_estimator import MovementEstimator, MovementEstimatorConfig
    from rehab_sim.core.knee_movement import MovementConfig
    from rehab_sim.core.knee_sim_config import KneeSimConfig
    from rehab_sim.core.knee_simulator import KneeSimulator
    sim = KneeSimulator(KneeSimConfig(), MovementConfig())
    est = MovementEstimator(MovementEstimatorConfig())
    ctl = KneeAssistance(KneeAssistanceConfig(mode='assist', assist_gain=0.5))
    t = [0.0]

    def controller() -> None:
        t[0] += 1e-3
        ctl.step(t[0], 0.1, 0.2, 1.0, (0.1, 0.2, 0.3))
    calls = {'knee_sim step (MuJoCo + wearer)': lambda: sim.step(0.5),
             'oscillator step (RK4)': lambda: est.step(0.3, 1e-3),
             'knee_assistance step': controller}
    return median_call_us(calls, number=200, repeat=15)


def hop_round_trip(env: Dict[str, str]) -> Dict[str, float]:
    """Median and p99 round trip of one DDS hop pair, µs."""
    echo = subprocess.Popen([sys.executable, '-m', 'rehab_scenarios.bench.hop', 'echo'], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        out = subprocess.run([sys.executable, '-m', 'rehab_scenarios.bench.hop', 'ping', '2000'], env=env,
                             capture_output=True, text=True, timeout=120).stdout
        return json.loads(out.strip().splitlines()[-1])
    finally:
        echo.send_signal(2)
        echo.wait(timeout=10)


def main() -> int:
    """Entry point (`ros2 run` executable)."""
    env = dict(os.environ, ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', '77'))
    duration = float(os.environ.get('BENCH_DURATION_S', '20'))
    runs = executor_runs('knee_assist', env, duration)
    hop = hop_round_trip(env)
    costs = core_costs_us()
    dispatch = dispatch_cost_us()
    tick_ms = 1.0 / runs['lean']['real_time_factor']
    lines = [
        f'{machine_line()}',
        '',
        f'Lockstep knee_assist graph at 1 kHz, four processes (knee_sim, adaptive_oscillator, '
        f'knee_assistance, session_recorder), {duration:.0f} s simulated, one run per executor, '
        'one after the other:',
        '',
        *executor_table(runs),
        '',
        'Where a tick goes (same machine, same session):',
        '',
        '| piece | median |', '|---|---|',
        *[f'| {name} | {us:.1f} µs |' for name, us in costs.items()],
        f"| one DDS round trip between two rclpy processes (2 hops + 2 callbacks) | {hop['median_us']:.0f} µs "
        f"(p99 {hop['p99_us']:.0f} µs) |",
        f"| one subscription callback (take a JointState + dispatch), CPU: LeanExecutor | {dispatch['lean']:.0f} µs |",
        f"| the same with rclpy's SingleThreadedExecutor | {dispatch['single']:.0f} µs "
        f"({dispatch['single'] / dispatch['lean']:.1f} ×) |",
        '',
        f"The cores together cost {sum(costs.values()):.0f} µs per tick. A tick crosses three hops "
        f"(sim → oscillator → controller → sim), ≈ {1.5 * hop['median_us'] / 1000:.2f} ms at the measured "
        'hop cost; the controller takes four messages per tick (state, force, oscillator, /clock) and '
        'the simulator publishes five (each reliable FastDDS publish to 3–4 readers costs ~0.1 ms of CPU). '
        f'With the recorder and diagnostics sharing the two cores, that is the {tick_ms:.2f} ms per tick. '
        'Separate Python processes at 1 kHz therefore do not reach real time here; the control rate '
        'is not lowered to hide it.',
    ]
    write_section('knee_assist', '\n'.join(lines))
    print('\n'.join(lines))
    return 0


if __name__ == '__main__':
    sys.exit(main())

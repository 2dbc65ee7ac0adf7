"""After a run: metrics.json, plots, and the headline printed for the user."""
from __future__ import annotations

import json
from pathlib import Path
import sys
from typing import Dict, Optional

from rehab_scenarios.lopes_report import LOPES_ANALYSES
from rehab_scenarios.scenario_types import Scenario
from rehab_session.core.bag_reader import BagError

HEADLINE = ('oscillator_final_frequency_rad_s', 'oscillator_convergence_time_s',
            'angle_estimate_rms_error_rad', 'human_torque_rms_nm', 'interaction_force_rms_n',
            'deadline_misses', 'real_time_factor', 'command_latency_median_ms',
            'command_latency_p99_ms')


def knee_assist_report(bag: Path, plots: Path, wall_s: float) -> Dict[str, Optional[float]]:
    """Metrics and plots of a knee_assist bag."""
    from rehab_scenarios.knee_bag import read_knee_series
    from rehab_scenarios.knee_metrics import knee_metrics
    from rehab_scenarios.knee_plots import plot_knee_session
    series, diagnostics = read_knee_series(bag)
    metrics = knee_metrics(series)
    sim = diagnostics.get('/knee_sim', {})
    metrics['deadline_misses'] = int(sim['deadline_misses']) if 'deadline_misses' in sim else None
    for key in ('latency_median_ms', 'latency_p99_ms'):
        if key in sim:
            metrics['command_' + key] = float(sim[key])
    if 'real_time_factor' in sim:
        metrics['real_time_factor'] = float(sim['real_time_factor'])
    elif wall_s > 0:
        metrics['real_time_factor'] = metrics['duration_s'] / wall_s
    else:
        metrics['real_time_factor'] = None
    plot_knee_session(series, plots)
    return metrics


ANALYSES = {'knee_assist': knee_assist_report, **LOPES_ANALYSES}


def write_report(scenario: Scenario, out: Path, wall_s: float) -> int:
    """Compute and write metrics.json and plots; print where they are. Returns an exit code."""
    try:
        metrics = ANALYSES[scenario.analysis](out / 'bag', out / 'plots', wall_s)
    except (BagError, ValueError) as err:
        print(f'scripts/scenario: cannot analyse {out / "bag"}: {err}', file=sys.stderr)
        return 1
    metrics['scenario'] = scenario.name
    (out / 'metrics.json').write_text(json.dumps(metrics, indent=2, sort_keys=True) + '\n')
    print(f'bag:     {out / "bag"}')
    print(f'plots:   {out / "plots"}')
    print(f'metrics: {out / "metrics.json"}')
    for key in HEADLINE:
        value = metrics.get(key)
        print(f'  {key:34s} {value:.4g}' if isinstance(value, float) else f'  {key:34s} {value}')
    return 0

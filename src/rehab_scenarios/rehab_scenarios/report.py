"""After a run: metrics.json, plots, and the headline printed for the user."""
from __future__ import annotations

import json
from pathlib import Path
import sys
from typing import Dict, List, Mapping, Optional

from rehab_scenarios.lopes_report import LOPES_ANALYSES, LOPES_HEADLINES
from rehab_scenarios.scenario_types import Scenario
from rehab_session.core.bag_reader import BagError

KNEE_HEADLINE = ('oscillator_final_frequency_rad_s', 'oscillator_convergence_time_s',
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
#: analysis -> metrics printed after a run, in this order (keyed like ANALYSES)
HEADLINES = {'knee_assist': KNEE_HEADLINE, **LOPES_HEADLINES}


def headline(analysis: str, metrics: Mapping) -> List[str]:
    """The lines printed after a run: the analysis's own HEADLINES keys (all scalars if it has none)."""
    keys = HEADLINES.get(analysis) or tuple(sorted(k for k, v in metrics.items()
                                                   if isinstance(v, (int, float)) or v is None))
    width = max([34] + [len(k) for k in keys])
    return [f'  {k:{width}s} {metrics.get(k):.4g}' if isinstance(metrics.get(k), float)
            else f'  {k:{width}s} {metrics.get(k)}' for k in keys]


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
    print('\n'.join(headline(scenario.analysis, metrics)))
    return 0

"""docs/benchmarks.md: one section per benchmark, replaced on each run, with machine and date."""
from __future__ import annotations

import datetime as dt
import json
import os
from pathlib import Path
import platform
import re
import subprocess
import tempfile
import timeit
from typing import Any, Callable, Dict

import numpy as np

PAGE = Path(__file__).resolve().parents[4] / 'docs' / 'benchmarks.md'
HEADER = ('# Benchmarks\n\nWritten by `scripts/bench NAME`; each section is replaced when its benchmark '
          'runs again. Numbers are from one run on the machine named in the section.\n')


def machine_line() -> str:
    """One line naming the machine, date and load."""
    cpu = 'unknown CPU'
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    load = ', '.join(f'{x:.2f}' for x in os.getloadavg())
    return (f'Measured {dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")} on {os.cpu_count()} × '
            f'{cpu}, {platform.system()} {platform.release()}, Python {platform.python_version()}; '
            f'load average before the run {load} (shared machine).')


def write_section(name: str, body: str) -> None:
    """Replace (or append) the section `name` of docs/benchmarks.md."""
    text = PAGE.read_text() if PAGE.exists() else HEADER
    section = f'<!-- bench:{name} -->\n## {name}\n\n{body.strip()}\n<!-- /bench:{name} -->\n'
    pattern = re.compile(rf'<!-- bench:{re.escape(name)} -->.*?<!-- /bench:{re.escape(name)} -->\n', re.S)
    text = pattern.sub(lambda _m: section, text) if pattern.search(text) else text.rstrip() + '\n\n' + section
    PAGE.write_text(text)


def scenario_metrics(name: str, env: Dict[str, str], duration_s: float) -> Dict[str, Any]:
    """Run scenario `name` once through scripts/scenario (own temp folder); return its metrics.json."""
    out = Path(tempfile.mkdtemp(prefix=f'bench_{name}_')) / 'run'
    subprocess.run([str(PAGE.parents[1] / 'scripts' / 'scenario'), name, '--duration', str(duration_s),
                    '--out', str(out)], env=env, check=True, capture_output=True, timeout=3600)
    return json.loads((out / 'metrics.json').read_text())


def median_call_us(calls: Dict[str, Callable[[], Any]], number: int, repeat: int) -> Dict[str, float]:
    """Median wall cost of one call of each callable, µs (`repeat` batches of `number` calls)."""
    return {name: float(np.median(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6)
            for name, fn in calls.items()}


#: executors compared by the graph benchmarks: ours (the default) and rclpy's
EXECUTORS = ('lean', 'single')


def executor_runs(name: str, env: Dict[str, str], duration_s: float) -> Dict[str, Dict[str, Any]]:
    """Scenario `name` once per executor (REHAB_EXECUTOR), one after the other, same machine."""
    return {ex: scenario_metrics(name, dict(env, REHAB_EXECUTOR=ex), duration_s) for ex in EXECUTORS}


def executor_table(runs: Dict[str, Dict[str, Any]]) -> list:
    """Markdown rows: real-time factor, tick time, latency and misses per executor, and the ratio."""
    def num(run, key):
        value = run.get(key)
        return value if isinstance(value, (int, float)) else float('nan')
    lean, single = runs['lean'], runs['single']
    rows = [('real-time factor (goal ≥ 1)', 'real_time_factor', '{:.3f}'),
            ('command latency, state published → command received, median [ms]', 'command_latency_median_ms',
             '{:.2f}'),
            ('command latency p99 [ms]', 'command_latency_p99_ms', '{:.2f}'),
            ('deadline misses', 'deadline_misses', '{:.0f}')]
    out = ['| quantity | LeanExecutor (default) | rclpy SingleThreadedExecutor | single / lean |',
           '|---|---|---|---|']
    tick = [1.0 / num(r, 'real_time_factor') for r in (lean, single)]
    out.append(f'| wall time per 1 ms tick [ms] | {tick[0]:.2f} | {tick[1]:.2f} | {tick[1] / tick[0]:.2f} |')
    for label, key, fmt in rows:
        a, b = num(lean, key), num(single, key)
        ratio = f'{b / a:.2f}' if a else 'n/a'
        out.append(f'| {label} | {fmt.format(a)} | {fmt.format(b)} | {ratio} |')
    return out

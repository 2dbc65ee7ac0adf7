"""Session analysis from a bag folder: summary, knee_assist metrics, plots, CSV export, gait cycles.

Pure numpy over :mod:`rehab_session.analysis.columns` (no ROS running). The knee_assist metrics
and main figure are the scenario package's own (rehab_scenarios.knee_metrics / knee_plots),
fed from the columnar reader instead of per-message decoding. Definitions (our choice, the
seeds are silent on them): a topic's rate is (count - 1) / (last - first receive time); gaps on
receive time and on header.stamp as :mod:`rehab_session.analysis.stats` defines them; a gait
cycle starts where the oscillator phase (report eq. (2.1) phi) wraps from near 2*pi to near 0.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
import re
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from rehab_session.analysis.columns import ColumnReader, TopicColumns
from rehab_session.analysis.progress import PhaseProgress, Progress, no_progress
from rehab_session.analysis.stats import (  # noqa: F401
    GAP_FACTOR,
    GAP_NOTE,
    command_publish_latency_ms,
    latency_percentiles,
    stamps_ns,
    topic_stats,
)

MAX_PLOT_POINTS = 20000
KNEE_TOPICS = ('/joint_states', '/knee/interaction_force', '/sim/knee/ground_truth',
               '/oscillator/state', '/knee_assistance/terms')
METRIC_SOURCES = {
    'deadline_misses, real_time_factor, command_latency_median_ms, command_latency_p99_ms':
        "the simulator's (/knee_sim) last /diagnostics status in the bag, as metrics.json takes them "
        '(latency: wall time from publishing a state to the simulator receiving its command)',
    'command_publish_latency_median_ms, command_publish_latency_p99_ms':
        'recomputed from the bag: MCAP publish_time (DDS source timestamp, wall clock) of the first '
        '/knee/command with a state\'s header.stamp minus that of the /joint_states it answers; excludes '
        'the command\'s delivery to the simulator, so a little below command_latency_*; null if the bag '
        'has no source timestamps',
    'other keys': 'recomputed from the bag by rehab_scenarios.knee_metrics (header.stamp time series)',
}
KNEE_FIELDS = {
    '/knee/interaction_force': ['header.stamp.sec', 'header.stamp.nanosec', 'wrench.force.x'],
    '/sim/knee/ground_truth': ['header.stamp.sec', 'header.stamp.nanosec', 'human_torque_nm',
                               'movement_frequency_rad_s'],
    '/oscillator/state': ['header.stamp.sec', 'header.stamp.nanosec', 'frequency_rad_s[0]',
                          'estimated_angle_rad', 'phase_rad'],
    '/knee_assistance/terms': ['header.stamp.sec', 'header.stamp.nanosec', 'assist_torque_nm',
                               'total_torque_nm'],
}


def stamps_s(tc: TopicColumns) -> np.ndarray:
    """header.stamp of every message of a topic, s (NaN where absent)."""
    c = tc.columns
    if 'header.stamp.sec' not in c:
        return np.full(len(tc.log_time_ns), np.nan)
    return c['header.stamp.sec'] + c['header.stamp.nanosec'] * 1e-9


def gait_cycles(t_s: np.ndarray, phase_rad: np.ndarray) -> np.ndarray:
    """Gait-cycle index of every sample: +1 at each wrap of the phase (drop larger than pi)."""
    if not len(phase_rad):
        return np.zeros(0, dtype=np.int64)
    wraps = np.concatenate(([False], np.diff(phase_rad) < -math.pi))
    return np.cumsum(wraps).astype(np.int64)


def cycle_table(t_s: np.ndarray, cycle: np.ndarray) -> List[Dict[str, float]]:
    """Start, end and duration (s) of each complete gait cycle."""
    rows = []
    starts = np.flatnonzero(np.diff(cycle) > 0) + 1
    for a, b in zip(starts[:-1], starts[1:]):
        rows.append({'cycle': int(cycle[a]), 'start_s': float(t_s[a]), 'end_s': float(t_s[b]),
                     'duration_s': float(t_s[b] - t_s[a])})
    return rows


class SessionAnalysis:
    """Everything `scripts/analyze` computes for one bag folder."""

    def __init__(self, bag_dir: Path, progress: Optional[PhaseProgress] = None) -> None:
        """Open the bag (BagError on bad input); ``progress`` reports reading, plots and CSV export."""
        self.reader = ColumnReader(Path(bag_dir))
        self.types = self.reader.bag.topics()
        self.progress = progress
        self.notes: List[str] = []
        self.data: Dict[str, TopicColumns] = {}

    def load(self, extra_topics: Sequence[str] = ()) -> None:
        """Read the knee fields, /diagnostics objects, and all fields of ``extra_topics``."""
        fields: Dict[str, Optional[Sequence[str]]] = {t: None for t in self.types}
        fields.update({t: f for t, f in KNEE_FIELDS.items() if t in self.types and t not in extra_topics})
        fields.pop('/diagnostics', None)
        objs = ['/diagnostics'] if '/diagnostics' in self.types else []
        self.data = self.reader.read(fields, objs, self._phase('reading'))
        for topic, tc in sorted(self.data.items()):
            if tc.note:
                self.notes.append(f'{topic} ({tc.type}): {tc.note}; skipped by analysis')

    def summary(self) -> Dict[str, Any]:
        """summary.json content: duration, per-topic counts/rates/gaps, metrics, notes."""
        times = [tc.log_time_ns for tc in self.data.values() if len(tc.log_time_ns)]
        t0 = int(min(t.min() for t in times)) if times else 0
        t1 = int(max(t.max() for t in times)) if times else 0
        topics = {}
        for topic, tc in sorted(self.data.items()):
            s = topic_stats(tc.log_time_ns, t0, stamps_ns(tc))
            s['type'] = tc.type
            s['slow_decoded'] = tc.slow_messages
            topics[topic] = s
        meta = {}
        try:
            meta = self.reader.bag.session_metadata()
        except Exception:  # noqa: BLE001 - metadata is optional
            pass
        out: Dict[str, Any] = {'bag': str(self.reader.bag.bag_dir), 'duration_s': (t1 - t0) * 1e-9,
                               'start_time_ns': t0, 'message_count': int(sum(len(t) for t in times)),
                               'topics': topics, 'gap_definitions': dict(GAP_NOTE),
                               'session': meta.get('rehab_session', {}),
                               'notes': list(self.notes)}
        if all(t in self.data for t in ('/joint_states',)):
            try:
                from rehab_scenarios.knee_metrics import knee_metrics
                out['knee_assist_metrics'] = {**knee_metrics(self.knee_series()), **self.sim_diagnostics(),
                                              **self.command_publish_latency()}
                out['knee_assist_metric_sources'] = dict(METRIC_SOURCES)
            except (ValueError, KeyError) as exc:
                self.notes.append(f'knee_assist metrics not computed: {exc}')
                out['notes'] = list(self.notes)
        return out

    def _phase(self, label: str) -> Progress:
        return self.progress.phase(label) if self.progress is not None else no_progress

    def knee_series(self, joint: str = 'knee') -> Any:
        """KneeSeries (rehab_scenarios.knee_metrics) of the session, as knee_bag.read_knee_series builds it."""
        from rehab_scenarios.knee_bag import dedup_stamps
        from rehab_scenarios.knee_metrics import KneeSeries
        js = self.data['/joint_states']
        idx = self._joint_index(js, joint)
        e = np.zeros(0)

        def col(topic: str, name: str) -> np.ndarray:
            tc = self.data.get(topic)
            return tc.columns.get(name, e) if tc is not None else e

        def st(topic: str) -> np.ndarray:
            tc = self.data.get(topic)
            return stamps_s(tc) if tc is not None else e

        keep = ~np.isnan(js.columns.get(f'position[{idx}]', np.full(len(js.log_time_ns), np.nan)))
        t_state, angle = dedup_stamps(stamps_s(js)[keep], js.columns.get(f'position[{idx}]', e)[keep])
        t_force, force = dedup_stamps(st('/knee/interaction_force'), col('/knee/interaction_force', 'wrench.force.x'))
        force_at_state = np.interp(t_state, t_force, force) if len(t_force) else np.zeros_like(t_state)
        return KneeSeries(
            t_state=t_state, angle_rad=angle, force_n=force_at_state,
            t_truth=st('/sim/knee/ground_truth'), human_torque_nm=col('/sim/knee/ground_truth', 'human_torque_nm'),
            true_frequency_rad_s=col('/sim/knee/ground_truth', 'movement_frequency_rad_s'),
            t_osc=st('/oscillator/state'), frequency_rad_s=col('/oscillator/state', 'frequency_rad_s[0]'),
            estimated_angle_rad=col('/oscillator/state', 'estimated_angle_rad'),
            t_terms=st('/knee_assistance/terms'), assist_torque_nm=col('/knee_assistance/terms', 'assist_torque_nm'),
            total_torque_nm=col('/knee_assistance/terms', 'total_torque_nm'))

    def _joint_index(self, js: TopicColumns, joint: str) -> int:
        names = [k for k in js.columns if re.fullmatch(r'position\[\d+\]', k)]
        first = self._first_joint_names()
        if joint in first:
            return first.index(joint)
        if not names:
            raise KeyError('no joint positions in /joint_states')
        raise KeyError(f'joint {joint!r} not in /joint_states names {first}')

    def _first_joint_names(self) -> List[str]:
        js = self.data.get('/joint_states')
        return list(js.first.name) if js is not None and js.first is not None else []

    def diagnostics_series(self) -> Dict[str, Dict[str, List[float]]]:
        """``{status name: {key: values over time}}`` of numeric diagnostics values, plus 't_s'."""
        tc = self.data.get('/diagnostics')
        out: Dict[str, Dict[str, List[float]]] = {}
        if tc is None:
            return out
        t0 = min((int(x.log_time_ns.min()) for x in self.data.values() if len(x.log_time_ns)), default=0)
        for t, msg in zip(tc.log_time_ns, tc.objects):
            if msg is None:
                continue
            for status in msg.status:
                d = out.setdefault(status.name, {'t_s': []})
                d['t_s'].append((int(t) - t0) * 1e-9)
                for kv in status.values:
                    try:
                        d.setdefault(kv.key, []).append(float(kv.value))
                    except ValueError:
                        pass
        return out

    def command_publish_latency(self, state: str = '/joint_states', cmd: str = '/knee/command') -> Dict[str, Any]:
        """command_publish_latency_{median,p99}_ms: state published -> its command published (MCAP publish_time)."""
        p = latency_percentiles(command_publish_latency_ms(self.data.get(state), self.data.get(cmd)))
        return {'command_publish_latency_median_ms': p['median_ms'], 'command_publish_latency_p99_ms': p['p99_ms']}

    def sim_diagnostics(self) -> Dict[str, Any]:
        """deadline_misses, real_time_factor, command latency of the simulator's last status (as report.py)."""
        last: Dict[str, str] = {}
        tc = self.data.get('/diagnostics')
        for msg in (tc.objects if tc else []):
            for status in (msg.status if msg is not None else []):
                if status.name == '/knee_sim':
                    last = {kv.key: kv.value for kv in status.values}
        def num(key: str) -> Optional[float]:
            return float(last[key]) if key in last else None
        return {'deadline_misses': int(last['deadline_misses']) if 'deadline_misses' in last else None,
                'real_time_factor': num('real_time_factor'), 'command_latency_median_ms': num('latency_median_ms'),
                'command_latency_p99_ms': num('latency_p99_ms')}

    def plots(self, out_dir: Path) -> List[Path]:
        """knee_assist.png (rehab_scenarios.knee_plots) and deadline_misses.png; decimated for drawing."""
        out_dir.mkdir(parents=True, exist_ok=True)
        paths: List[Path] = []
        show, total = self._phase('plots'), 1 + ('/joint_states' in self.data)
        show(0, total)
        if '/joint_states' in self.data:
            from rehab_scenarios.knee_plots import plot_knee_session
            paths.append(plot_knee_session(decimate_series(self.knee_series()), out_dir))
            show(1, total)
        paths.append(plot_diagnostics(self.diagnostics_series(), out_dir / 'deadline_misses.png'))
        show(total, total)
        return paths

    def export_csv(self, topics: Sequence[str], out_dir: Path) -> List[Path]:
        """One CSV per topic: log_time_s, stamp_s, every numeric field, gait_cycle and phase_rad."""
        out_dir.mkdir(parents=True, exist_ok=True)
        osc = self.data.get('/oscillator/state')
        phase_t = stamps_s(osc) if osc is not None and 'phase_rad' in osc.columns else None
        paths = []
        show = self._phase('csv')
        for i, topic in enumerate(topics):
            show(i, len(topics))
            tc = self.data.get(topic)
            if tc is None:
                self.notes.append(f'{topic}: not in the bag; no CSV written')
                continue
            if tc.note or tc.objects:
                self.notes.append(f'{topic}: {tc.note or "not a fixed-field topic"}; no CSV written')
                continue
            cols = frame(tc, self._first_joint_names() if tc.type == 'sensor_msgs/msg/JointState' else None)
            if phase_t is not None and len(phase_t) and osc is not None:
                add_gait_columns(cols, phase_t, osc.columns['phase_rad'])
            path = out_dir / (re.sub(r'[^A-Za-z0-9]+', '_', topic).strip('_') + '.csv')
            write_csv(path, cols)
            paths.append(path)
        if phase_t is not None and osc is not None:
            rows = cycle_table(phase_t, gait_cycles(phase_t, osc.columns['phase_rad']))
            p = out_dir / 'gait_cycles.csv'
            write_csv(p, {k: np.array([r[k] for r in rows]) for k in ('cycle', 'start_s', 'end_s', 'duration_s')})
            paths.append(p)
        show(len(topics), len(topics))
        return paths


def frame(tc: TopicColumns, joint_names: Optional[List[str]] = None) -> Dict[str, np.ndarray]:
    """pandas-friendly columns (``pandas.DataFrame(frame(...))``): flat names, one row per message.

    JointState arrays are named by joint (``position.knee``) when ``joint_names`` is given.
    """
    cols: Dict[str, np.ndarray] = {'log_time_s': tc.log_time_ns * 1e-9}
    if 'header.stamp.sec' in tc.columns:
        cols['stamp_s'] = stamps_s(tc)
    for k, v in tc.columns.items():
        if k.startswith('header.stamp.'):
            continue
        m = re.fullmatch(r'(position|velocity|effort)\[(\d+)\]', k)
        if joint_names and m and int(m.group(2)) < len(joint_names):
            k = f'{m.group(1)}.{joint_names[int(m.group(2))]}'
        cols[k] = v
    return cols


def add_gait_columns(cols: Dict[str, np.ndarray], phase_t: np.ndarray, phase: np.ndarray) -> None:
    """Add phase_rad and gait_cycle (zero-order hold of the oscillator phase at each row's stamp)."""
    t = cols.get('stamp_s', cols['log_time_s'])
    idx = np.clip(np.searchsorted(phase_t, t, side='right') - 1, 0, len(phase_t) - 1)
    cols['phase_rad'] = phase[idx]
    cols['gait_cycle'] = gait_cycles(phase_t, phase)[idx]


def write_csv(path: Path, cols: Dict[str, np.ndarray]) -> None:
    """Write equal-length columns as CSV with a header row (%.9g floats)."""
    names = list(cols)
    n = len(next(iter(cols.values()))) if cols else 0
    with open(path, 'w', encoding='utf-8') as fh:
        fh.write(','.join(names) + '\n')
        if n:
            table = np.column_stack([np.asarray(cols[k], dtype=np.float64) for k in names])
            np.savetxt(fh, table, delimiter=',', fmt='%.9g')


def decimate_series(s: Any, max_points: int = MAX_PLOT_POINTS) -> Any:
    """Every k-th sample of each KneeSeries array so no line has more than ``max_points``."""
    changes = {}
    for f in dataclasses.fields(s):
        v = getattr(s, f.name)
        step = max(1, int(math.ceil(len(v) / max_points)))
        changes[f.name] = v[::step]
    return dataclasses.replace(s, **changes)


def plot_diagnostics(series: Dict[str, Dict[str, List[float]]], path: Path) -> Path:
    """deadline_misses and real_time_factor of every node that reports them, over receive time."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for name, d in sorted(series.items()):
        for i, key in enumerate(('deadline_misses', 'real_time_factor')):
            if key in d and len(d[key]) == len(d['t_s']):
                ax[i].step(d['t_s'], d[key], where='post', label=name)
    ax[0].set_ylabel('deadline misses [-]')
    ax[1].set_ylabel('real-time factor [-]')
    ax[1].set_xlabel('time since bag start [s]')
    for a in ax:
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(loc='upper left', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path

"""Per-topic timing statistics and the bag-side command latency (pure numpy).

Gap rule (our choice): an interval between consecutive times longer than ``GAP_FACTOR`` times the
topic's median interval. It is applied to two clocks, reported separately:
- log time (receive time on the ROS clock, as rosbag2 stamps it): ``log_time_gaps`` = receive
  jitter or a recorder stall; the data may still be complete;
- ``header.stamp`` (the source's own sample time, topics with a top-level std_msgs/Header):
  ``header_stamp_gaps`` = samples the source did not produce or that were lost. Repeated stamps
  (e.g. the simulator's lockstep start-up re-send) are counted and left out of the intervals.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np

from rehab_session.analysis.columns import TopicColumns

GAP_FACTOR = 5.0
LARGEST = 5

GAP_NOTE = {
    'log_time_gaps': 'intervals between receive times (log time, ROS clock) > '
                     f'{GAP_FACTOR:g} x the median: receive jitter or recorder stalls, not lost data',
    'header_stamp_gaps': 'intervals between distinct header.stamp values > '
                         f'{GAP_FACTOR:g} x the median: samples the source did not produce or that were '
                         'lost (null: no header, or a topic with several publishers such as /diagnostics)',
}


def gaps(t_ns: np.ndarray, t0_ns: int) -> Dict[str, Any]:
    """Median interval, gap count, max interval and the largest gaps of sorted times (ns)."""
    out: Dict[str, Any] = {'median_s': None, 'gaps': 0, 'max_s': None, 'largest': []}
    if len(t_ns) < 2:
        return out
    dt = np.diff(t_ns) * 1e-9
    med = float(np.median(dt))
    out.update(median_s=med, max_s=float(dt.max()))
    if med > 0:
        big = np.flatnonzero(dt > GAP_FACTOR * med)
        out['gaps'] = int(len(big))
        top = big[np.argsort(dt[big])[::-1][:LARGEST]]
        out['largest'] = [{'start_s': float((t_ns[i] - t0_ns) * 1e-9), 'length_s': float(dt[i])}
                          for i in sorted(top)]
    return out


def topic_stats(t_ns: np.ndarray, t0_ns: int, stamps_ns: Optional[np.ndarray] = None) -> Dict[str, Any]:
    """Count, rate (Hz) and gaps of one topic on log time and, if given, on header stamps (ns).

    ``start_s`` of a gap is relative to ``t0_ns`` (the bag's first log time) on either clock.
    """
    t = np.sort(np.asarray(t_ns, dtype=np.int64))
    n = len(t)
    span = (t[-1] - t[0]) * 1e-9 if n > 1 else 0.0
    g = gaps(t, t0_ns)
    out: Dict[str, Any] = {'count': int(n), 'rate_hz': (n - 1) / span if span > 0 else None,
                           'median_log_interval_s': g['median_s'], 'log_time_gaps': g['gaps'],
                           'max_log_gap_s': g['max_s'], 'largest_log_gaps': g['largest'],
                           'median_stamp_interval_s': None, 'header_stamp_gaps': None,
                           'max_stamp_gap_s': None, 'largest_stamp_gaps': [], 'repeated_stamps': None}
    if stamps_ns is not None and n:
        u = np.sort(np.asarray(stamps_ns, dtype=np.int64))
        if len(u):
            u = u[np.concatenate(([True], np.diff(u) != 0))]   # distinct (np.unique is far slower here)
        s = gaps(u, t0_ns)
        out.update(median_stamp_interval_s=s['median_s'], header_stamp_gaps=s['gaps'],
                   max_stamp_gap_s=s['max_s'], largest_stamp_gaps=s['largest'],
                   repeated_stamps=int(len(stamps_ns) - len(u)))
    return out


def stamps_ns(tc: TopicColumns) -> Optional[np.ndarray]:
    """header.stamp of every message of a fixed-field topic, ns (unreadable ones left out); None: no header.

    Topics read as objects (/diagnostics: many publishers, stamps on different clocks) give None.
    """
    c = tc.columns
    if 'header.stamp.sec' not in c or 'header.stamp.nanosec' not in c:
        return None
    sec, nsec = c['header.stamp.sec'], c['header.stamp.nanosec']
    ok = ~(np.isnan(sec) | np.isnan(nsec))
    return sec[ok].astype(np.int64) * 1_000_000_000 + nsec[ok].astype(np.int64)


def command_publish_latency_ms(state: Optional[TopicColumns], cmd: Optional[TopicColumns]) -> np.ndarray:
    """:func:`answer_latency_ms` of two topics from their header stamps and MCAP publish times (ns);
    empty when either is missing or the bag holds no source timestamps (publish time = log time)."""
    args = []
    for tc in (state, cmd):
        st = stamps_ns(tc) if tc is not None else None
        if st is None or len(tc.publish_time_ns) != len(st) or (tc.publish_time_ns < 0).any() \
                or np.array_equal(tc.publish_time_ns, tc.log_time_ns):
            return np.zeros(0)
        args += [st, tc.publish_time_ns]
    return answer_latency_ms(*args)


def answer_latency_ms(state_stamp: np.ndarray, state_pub: np.ndarray, cmd_stamp: np.ndarray,
                      cmd_pub: np.ndarray) -> np.ndarray:
    """Per answered state: publish time of its first command - last publish of the state before it, ms.

    Stamps and publish times in ns; a command answers the state with the same header.stamp.
    """
    if not len(state_stamp) or not len(cmd_stamp):
        return np.zeros(0)
    o = np.lexsort((state_pub, state_stamp))
    ss, sp = state_stamp[o], state_pub[o]
    o = np.lexsort((cmd_pub, cmd_stamp))
    cs, cp = cmd_stamp[o], cmd_pub[o]
    first = np.concatenate(([True], np.diff(cs) != 0))
    cs, cp = cs[first], cp[first]
    lo = np.searchsorted(ss, cs, 'left')
    j = np.searchsorted(ss, cs, 'right') - 1
    ok = j >= lo
    cs, cp, lo, j = cs[ok], cp[ok], lo[ok], j[ok]
    for k in np.flatnonzero(sp[j] > cp):        # a re-send after the command: take an earlier publish
        while j[k] > lo[k] and sp[j[k]] > cp[k]:
            j[k] -= 1
    lat = (cp - sp[j]) * 1e-6
    return lat[lat >= 0]


def latency_percentiles(lat_ms: np.ndarray) -> Dict[str, Optional[float]]:
    """Median and p99 (ms) as the simulator's StepGate reports them; None without samples."""
    if not len(lat_ms):
        return {'median_ms': None, 'p99_ms': None}
    med, p99 = np.percentile(np.asarray(lat_ms), [50.0, 99.0])
    return {'median_ms': float(med), 'p99_ms': float(p99)}

"""Benchmark: session_recorder CPU share and loss while bag_replay plays the knee topic set in real time.

``python -m rehab_session.bench.recorder [--seconds S] [--no-docs]`` prints a markdown section and
writes it into docs/benchmarks.md (section 'recorder', rehab_scenarios.bench.report). Load: the six
1 kHz topics of the knee graph + 1 Hz diagnostics (synthetic bag, bench.analysis.synthesise) played at
rate 1 by bag_replay, i.e. the full knee graph's traffic at real time (6 kHz); run once in wall time and
once in sim time (bag_replay publishes /clock too, 7 kHz, recorder use_sim_time). CPU share = recorder
utime+stime (/proc/<pid>/stat) over the playback wall time, in % of one core. The floor: on playbacks
of their own, bench/bare_subscriber.py subscribes and takes like the recorder and keeps nothing.
"""
from __future__ import annotations

import argparse
from collections import Counter
import os
from pathlib import Path
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any, Callable, Dict, List, Optional


def _cpu_s(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _threads_s(pid: int) -> dict:
    """CPU seconds per thread group of ``pid``: Fast DDS threads (``dds.*``) and the rest (Python)."""
    out = {'dds': 0.0, 'python': 0.0}
    for t in Path(f'/proc/{pid}/task').iterdir():
        try:
            name = (t / 'comm').read_text().strip()
            f = (t / 'stat').read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        out['dds' if name.startswith('dds.') else 'python'] += (int(f[11]) + int(f[12])) / os.sysconf('SC_CLK_TCK')
    return out


def _exe(name: str) -> str:
    ws = Path(os.environ.get('REHAB_WS', Path(__file__).resolve().parents[4] / 'ros_ws'))
    return str(ws / 'install' / 'rehab_session' / 'lib' / 'rehab_session' / name)


def _resume(env: dict) -> None:
    """Call /bag_replay/resume from this process (rclpy client on the benchmark's domain)."""
    os.environ.update(env)
    import rclpy
    from std_srvs.srv import Trigger
    rclpy.init()
    node = rclpy.create_node('recorder_bench')
    try:
        cli = node.create_client(Trigger, '/bag_replay/resume')
        if not cli.wait_for_service(timeout_sec=20.0):
            raise RuntimeError('/bag_replay/resume not available')
        fut = cli.call_async(Trigger.Request())
        rclpy.spin_until_future_complete(node, fut, timeout_sec=10.0)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _subscriber(tmp: Path, sim_time: bool, bare: bool, env: dict) -> subprocess.Popen:
    """The measured process: session_recorder, or (``bare``) the floor, bench/bare_subscriber.py."""
    from rehab_session.bench.analysis import streams
    if bare:
        played = [t for t, *_ in streams(with_command=True)] + (['/clock'] if sim_time else [])
        return subprocess.Popen([sys.executable, '-m', 'rehab_session.bench.bare_subscriber', *played], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return subprocess.Popen([_exe('session_recorder'), '--ros-args', '-p', f'output_dir:={tmp / "rec"}',
                             '-p', f'use_sim_time:={str(sim_time).lower()}',
                             '-p', 'exclude_regex:=^/(rosout|parameter_events|diagnostics)$'],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _run(seconds: float, sim_time: bool, bare: bool = False, rate: float = 1.0) -> Dict[str, Any]:
    """One playback of the knee topic set into the recorder (or the bare subscriber); returns counts,
    wall time and CPU seconds."""
    from rehab_session.bench.analysis import synthesise
    from rehab_session.core.bag_reader import BagReader
    tmp = Path(tempfile.mkdtemp(prefix='rehab_recbench_'))
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 230)), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    procs: List[subprocess.Popen] = []
    try:
        n_src = synthesise(tmp / 'src', seconds)
        rec = _subscriber(tmp, sim_time, bare, env)
        procs.append(rec)
        time.sleep(2.0)
        play = subprocess.Popen([_exe('bag_replay'), '--ros-args', '-p', f'bag:={tmp / "src"}',
                                 '-p', 'exclude_regex:=^/diagnostics$', '-p', 'start_paused:=true',
                                 '-p', f'publish_clock:={str(sim_time).lower()}', '-p', f'rate:={rate:.3f}'],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        procs.append(play)
        time.sleep(3.0)   # discovery and matching before anything is sent
        subprocess.run(['ros2', 'service', 'call', '/bag_replay/resume', 'std_srvs/srv/Trigger'], env=env,
                       capture_output=True, timeout=30) if shutil.which('ros2') else _resume(env)
        c0, w0, th0 = _cpu_s(rec.pid), time.monotonic(), _threads_s(rec.pid)
        line = ''
        while 'finished' not in line and play.poll() is None:
            line = play.stdout.readline() if play.stdout else ''
        c1, w1, th1 = _cpu_s(rec.pid), time.monotonic(), _threads_s(rec.pid)
        time.sleep(2.0)  # retransmissions after a starved moment; stop() then takes what is queued
        rec.send_signal(signal.SIGINT)
        out = rec.communicate(timeout=30)[0] or ''
        n_pub = n_src - int(seconds)  # diagnostics were not played
        n_pub += int(seconds * 1000) if sim_time else 0  # bag_replay: one /clock per 1 ms step
        if bare:
            n_rec, short, size = int(out.rsplit('taken ', 1)[1].split()[0]) if 'taken ' in out else -1, {}, 0
        else:
            per_topic = Counter(m.topic for m in BagReader(tmp / 'rec').messages(decode=False))
            n_rec, size = sum(per_topic.values()), sum(f.stat().st_size for f in (tmp / 'rec').glob('*.mcap'))
            short = {t: int(seconds * 1000) - n for t, n in per_topic.items() if n < int(seconds * 1000)}
        return {'n_pub': n_pub, 'n_rec': n_rec, 'short': short, 'size': size, 'wall': w1 - w0,
                'cpu': c1 - c0, 'dds': th1['dds'] - th0['dds'], 'python': th1['python'] - th0['python']}
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        shutil.rmtree(tmp, ignore_errors=True)


def _in_scenario(seconds: float) -> Dict[str, Any]:
    """The recorder's CPU share in a real knee_assist run (lockstep, all nodes; runner.py starts it), and
    beside it the bare subscriber on the same topics: samples utime+stime every 0.2 s and rates the middle
    of the recorder's life (start-up and close left out)."""
    domain = str(random.randint(100, 230))
    env = dict(os.environ, ROS_DOMAIN_ID=domain, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    out = Path(tempfile.mkdtemp(prefix='rehab_recbench_scn_'))
    bare = _subscriber(out, True, True, env)
    run = subprocess.Popen([sys.executable, '-m', 'rehab_scenarios.runner', 'knee_assist', '--duration',
                            f'{seconds:g}', '--out', str(out / 'run')], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    samples: List[Any] = []  # (monotonic s, recorder CPU s, bare subscriber CPU s)
    pid = None
    try:
        while run.poll() is None:
            pid = pid or _find_recorder(domain)
            try:
                samples.append((time.monotonic(), _cpu_s(pid), _cpu_s(bare.pid))) if pid else None
            except OSError:
                pid = None
            time.sleep(0.2)
        n = len(samples)
        (t0, c0, b0), (t1, c1, b1) = samples[n // 4], samples[(9 * n) // 10]
        meta = (out / 'run' / 'bag' / 'metadata.yaml').read_text()
        count = int(meta.split('message_count:', 1)[1].split()[0])
        return {'cpu_pct': 100 * (c1 - c0) / (t1 - t0), 'bare_pct': 100 * (b1 - b0) / (t1 - t0),
                'messages': count, 'wall': samples[-1][0] - samples[0][0]}
    finally:
        for p in (run, bare):
            if p.poll() is None:
                p.kill()
                p.wait()
        shutil.rmtree(out, ignore_errors=True)


def _find_recorder(domain: str) -> Optional[int]:
    """PID of the session_recorder process on ROS_DOMAIN_ID ``domain`` (from /proc), or None."""
    for proc in Path('/proc').iterdir():
        try:
            if proc.name.isdigit() and b'session_recorder' in (proc / 'cmdline').read_bytes() and \
                    f'ROS_DOMAIN_ID={domain}'.encode() in (proc / 'environ').read_bytes().split(b'\0'):
                return int(proc.name)
        except OSError:
            continue
    return None


def main(argv: Optional[List[str]] = None) -> int:
    """Run the benchmark (wall time, then sim time) and print the markdown section."""
    ap = argparse.ArgumentParser(prog='python -m rehab_session.bench.recorder')
    ap.add_argument('--seconds', type=float, default=10.0, help='played session length [s]')
    ap.add_argument('--no-docs', action='store_true', help='do not write docs/benchmarks.md')
    args = ap.parse_args(argv)
    from rehab_scenarios.bench.report import machine_line, write_section
    head = machine_line()
    r = [_run(args.seconds, False), _run(args.seconds, True)]
    for x, floor in zip(r, [_run(args.seconds, False, bare=True), _run(args.seconds, True, bare=True)]):
        x['bare'], x['n_bare'] = floor['cpu'] / floor['wall'] * x['wall'], floor['n_rec']  # CPU s over x's wall
    faster = [(k, _run(args.seconds, False, rate=k)) for k in (2.0, 4.0)]  # wall time, played faster
    live = _in_scenario(args.seconds)

    def row(name: str, fmt: Callable[[Dict[str, Any]], str], goal: str = '') -> str:
        return f'| {name} | {fmt(r[0])} | {fmt(r[1])} | {goal} |'

    def pct(key: str) -> Callable[[Dict[str, Any]], str]:
        return lambda x: f'{100 * x[key] / x["wall"]:.1f} %'
    body = '\n'.join([
        head, '',
        f'Load: bag_replay plays {args.seconds:g} s of the complete knee graph\'s 1 kHz topics (joint states, '
        'interaction force, ground truth, oscillator state, assistance terms, actuator command: 6 topics, '
        'reliable) at rate 1 into `session_recorder` (queue_depth 5000, record all). Wall time: `use_sim_time` false, '
        'no /clock. Sim time (as in the scenarios): bag_replay also publishes /clock at 1 kHz '
        '(`publish_clock`), the recorder runs with `use_sim_time` true, records /clock and stamps from it.', '',
        '| quantity | wall time | sim time | goal |', '|---|---|---|---|',
        row('messages published / recorded', lambda x: f'{x["n_pub"]:.0f} / {x["n_rec"]:.0f}' + ''.join(
            f', {t} short by {n}' for t, n in x['short'].items()), 'no loss'),
        row('sustained rate', lambda x: f'{x["n_rec"] / x["wall"]:.0f} msg/s, '
            f'{x["size"] / x["wall"] / 1e6:.2f} MB/s (zstd)'),
        row('recorder CPU, % of one core', pct('cpu'), '< 10 %'),
        row('of which Fast DDS receive threads (`dds.*`)', pct('dds')),
        row('of which the Python thread (take_message, stamping, MCAP, executor)', pct('python')),
        row('floor: bare subscriber, next playback (same QoS, takes every message, keeps none)',
            lambda x: f'{100 * x["bare"] / x["wall"]:.1f} % ({x["n_bare"]} taken)'),
        row('recorder / floor', lambda x: f'{x["cpu"] / x["bare"]:.2f}' if x['bare'] else 'n/a'),
        row('recorder minus floor (stamping, MCAP, zstd, files, executor)',
            lambda x: f'{100 * (x["cpu"] - x["bare"]) / x["wall"]:.1f} %'),
        '', 'Faster playback (wall time, same bag, bag_replay `rate`), to find the highest rate recorded with '
        'no loss; bag_replay itself may not reach the asked rate:', '',
        '| rate | offered (achieved by bag_replay) | published / recorded | recorder CPU, % of one core |',
        '|---|---|---|---|',
        *[f'| {k:g} | {x["n_pub"] / x["wall"]:.0f} msg/s | {x["n_pub"]:.0f} / {x["n_rec"]:.0f} | '
          f'{100 * x["cpu"] / x["wall"]:.1f} % |' for k, x in [(1.0, r[0])] + faster],
        '', f'In the live knee graph itself (`scripts/scenario knee_assist --duration {args.seconds:g}`: '
        f'knee_sim, adaptive_oscillator, knee_assistance and the recorder in lockstep, at the real-time factor '
        f'this machine gives), the recorder wrote {live["messages"]} messages in {live["wall"]:.0f} s of wall time '
        f'({live["messages"] / live["wall"]:.0f} msg/s) and used {live["cpu_pct"]:.1f} % of one core (middle of '
        f'its run; start-up and close left out); the bare subscriber on the same topics beside it used '
        f'{live["bare_pct"]:.1f} % (recorder / floor {live["cpu_pct"] / live["bare_pct"]:.2f}). At real time '
        'the same graph would offer the 7 kHz above.',
        '', 'The floor is what any rclpy subscriber pays for these messages: Fast DDS\'s shared-memory '
        'receive thread (~10 us per message here) and `take_message` (~5 us), measured in this run by the '
        'bare subscriber on a playback of its own right after the recorder\'s; a C++ recorder (rosbag2) '
        'would still pay the receive thread. An idle rclpy executor wake-up costs ~0.6 ms (an idle '
        'recorder: 1.4 % of a core at poll_period_s 0.1, 0.8 % at 0.2), '
        'hence one 5 Hz timer (poll_period_s 0.2). '
        'In sim time the recorder reads /clock once: the '
        'recorded samples feed its receive-time map, and rclpy\'s own /clock subscription (one executor '
        'callback per message; with it the sim-time run measured 23.9 % of a core on 2026-12-14) is replaced '
        'by setting the ROS clock from that map after each poll. /clock samples missing under load are lost '
        'before the recorder takes them: the /clock publisher keeps the last 10 (CLOCK_QOS), so a sample '
        'the receiving side missed during a >10 ms starvation cannot be resent; the other topics are '
        'published with a deeper history.',
        '', f'`python -m rehab_session.bench.recorder --seconds {args.seconds:g}`'])
    print(body)
    if not args.no_docs:
        write_section('recorder', body)
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""Benchmark: session_recorder CPU share and loss while bag_replay plays the knee topic set in real time.

``python -m rehab_session.bench.recorder [--seconds S] [--no-docs]`` prints a markdown section and
writes it into docs/benchmarks.md (section 'recorder', rehab_scenarios.bench.report). Load: the five
1 kHz knee topics + 1 Hz diagnostics (synthetic bag, bench.analysis.synthesise) played at rate 1
by bag_replay, i.e. the traffic of the full knee graph at real time (5 kHz). CPU share = recorder
utime+stime (/proc/<pid>/stat) over the playback wall time, in % of one core.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import List, Optional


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


def main(argv: Optional[List[str]] = None) -> int:
    """Run the benchmark and print the markdown section."""
    ap = argparse.ArgumentParser(prog='python -m rehab_session.bench.recorder')
    ap.add_argument('--seconds', type=float, default=10.0, help='played session length [s]')
    ap.add_argument('--no-docs', action='store_true', help='do not write docs/benchmarks.md')
    args = ap.parse_args(argv)
    from rehab_scenarios.bench.report import machine_line, write_section
    from rehab_session.bench.analysis import synthesise
    from rehab_session.core.bag_reader import BagReader
    tmp = Path(tempfile.mkdtemp(prefix='rehab_recbench_'))
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 230)), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    procs: List[subprocess.Popen] = []
    try:
        n_src = synthesise(tmp / 'src', args.seconds)
        rec = subprocess.Popen([_exe('session_recorder'), '--ros-args', '-p', f'output_dir:={tmp / "rec"}',
                                '-p', 'use_sim_time:=false',
                                '-p', 'exclude_regex:=^/(rosout|parameter_events|diagnostics)$'],
                               env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(rec)
        time.sleep(2.0)
        play = subprocess.Popen([_exe('bag_replay'), '--ros-args', '-p', f'bag:={tmp / "src"}',
                                 '-p', 'exclude_regex:=^/diagnostics$', '-p', 'start_paused:=true'],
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
        rec.wait(timeout=30)
        n_rec = sum(1 for _ in BagReader(tmp / 'rec').messages(decode=False))
        size = sum(f.stat().st_size for f in (tmp / 'rec').glob('*.mcap'))
        n_pub = n_src - int(args.seconds)  # diagnostics were not played
        wall = w1 - w0
        body = '\n'.join([
            machine_line(), '',
            f'Load: bag_replay plays {args.seconds:g} s of the knee topic set (5 topics at 1 kHz, reliable) at '
            'rate 1 into `session_recorder` (queue_depth 5000).', '',
            '| quantity | value | goal |', '|---|---|---|',
            f'| messages published / recorded | {n_pub} / {n_rec} | no loss |',
            f'| sustained rate | {n_rec / wall:.0f} msg/s, {size / wall / 1e6:.2f} MB/s on disk (zstd) | |',
            f'| recorder CPU | {100 * (c1 - c0) / wall:.1f} % of one core | < 10 % |',
            f'| of which Fast DDS receive threads (`dds.*`) | {100 * (th1["dds"] - th0["dds"]) / wall:.1f} % | |',
            f'| of which the Python thread (take_message, stamping, MCAP, executor) | '
            f'{100 * (th1["python"] - th0["python"]) / wall:.1f} % | |',
            '', 'Floor not set by this code: the middleware receive thread (~10-12 us per message) and '
            '`take_message` itself (~5 us per message measured in isolation, message info dict included) '
            'are ~8 % of a core at 5 kHz; an idle rclpy executor wake-up costs ~0.75 ms (1.5 % at 20 Hz), '
            'hence one 10 Hz timer (poll_period_s 0.1).',
            '', f'`python -m rehab_session.bench.recorder --seconds {args.seconds:g}`'])
        print(body)
        if not args.no_docs:
            write_section('recorder', body)
        return 0
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    sys.exit(main())

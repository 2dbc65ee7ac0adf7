"""`scripts/analyze BAG [--out DIR] [--csv TOPIC]... [--no-plots]`: offline analysis of a session.

Writes DIR/summary.json (duration, per-topic counts, rates, log-time and header-stamp gaps,
knee_assist metrics), DIR/plots/*.png and, with --csv, DIR/csv/<topic>.csv (+ gait_cycles.csv).
No ROS needs to run. A missing, truncated or foreign bag folder, or a file, gives one error line
and exit code 1. Keys and exit codes: docs/interfaces.md, "Command-line tools".
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time
from typing import List, Optional

from rehab_session.core.bag_reader import BagError


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(prog='scripts/analyze', description=__doc__.split('\n\n')[0])
    p.add_argument('bag', type=Path, help='bag folder (metadata.yaml + *.mcap)')
    p.add_argument('--out', type=Path, help='output folder (default: BAG/../analysis)')
    p.add_argument('--csv', action='append', default=[], metavar='TOPIC',
                   help='export this topic to CSV (repeatable; "all" = every fixed-field topic)')
    p.add_argument('--no-plots', action='store_true', help='skip the PNG plots')
    p.add_argument('--quiet', action='store_true',
                   help='no progress output (default: a bar on a terminal, else one line per phase)')
    return p.parse_args(argv)


def main(argv: Optional[List[str]] = None) -> int:
    """Run the analysis; returns the exit code."""
    args = parse_args(argv)
    from rehab_session.analysis.progress import PhaseProgress
    from rehab_session.analysis.session import SessionAnalysis
    out = (args.out or args.bag.resolve().parent / 'analysis').resolve()
    t_start = time.monotonic()
    try:
        an = SessionAnalysis(args.bag, None if args.quiet else PhaseProgress(sys.stderr))
        csv_topics = [t for t in args.csv if t != 'all']
        if 'all' in args.csv:
            csv_topics = sorted(t for t in an.types if t != '/diagnostics')
        an.load(csv_topics)
        out.mkdir(parents=True, exist_ok=True)
        summary = an.summary()
        if not args.no_plots:
            summary['plots'] = [str(p) for p in an.plots(out / 'plots')]
        if csv_topics:
            summary['csv'] = [str(p) for p in an.export_csv(csv_topics, out / 'csv')]
        summary['notes'] = an.notes
        summary['analysis_wall_s'] = time.monotonic() - t_start
        (out / 'summary.json').write_text(json.dumps(summary, indent=2, sort_keys=True) + '\n')
    except BagError as err:
        print(f'analyze: {err}', file=sys.stderr)
        return 1
    except OSError as err:
        print(f'analyze: cannot write {out}: {err.strerror or err}', file=sys.stderr)
        return 1
    for note in an.notes:
        print(f'note: {note}', file=sys.stderr)
    print(f'summary: {out / "summary.json"} ({summary["message_count"]} messages, '
          f'{summary["duration_s"]:.1f} s, analysed in {summary["analysis_wall_s"]:.1f} s)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

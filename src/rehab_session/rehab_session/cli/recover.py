"""``bag_recover BAG_DIR [-o OUT_DIR]``: rebuild a readable bag from a crashed recording."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import List, Optional

from rehab_session.core.bag_reader import BagError
from rehab_session.core.recovery import recover_bag


def main(argv: Optional[List[str]] = None) -> int:
    """Run the recovery; prints one line per outcome; exit 0 on success, 1 on error."""
    parser = argparse.ArgumentParser(prog='bag_recover', description=__doc__)
    parser.add_argument('bag_dir', type=Path, help='damaged bag folder')
    parser.add_argument('-o', '--output', type=Path, default=None,
                        help='output folder (default: <bag_dir>_recovered)')
    args = parser.parse_args(argv)
    out = args.output or args.bag_dir.with_name(args.bag_dir.name + '_recovered')
    try:
        report = recover_bag(args.bag_dir, out)
    except (BagError, OSError) as exc:
        print(f'bag_recover: error: {exc}', file=sys.stderr)
        return 1
    print(f'bag_recover: {report.message_count} messages in {len(report.files)} file(s) -> {out}'
          f' (damaged: {", ".join(report.damaged) or "none"})')
    return 0


if __name__ == '__main__':
    sys.exit(main())

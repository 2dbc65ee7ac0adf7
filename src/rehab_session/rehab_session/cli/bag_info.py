"""``bag_info BAG_DIR``: check a bag folder and print topics and message counts."""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path
import sys
from typing import List, Optional

from rehab_session.core.bag_reader import BagError, BagReader


def main(argv: Optional[List[str]] = None) -> int:
    """Print ``topic type count`` lines; exit 1 with one error line if the bag is unreadable."""
    parser = argparse.ArgumentParser(prog='bag_info', description=__doc__)
    parser.add_argument('bag_dir', type=Path, help='bag folder')
    parser.add_argument('--decode', action='store_true', help='also decode every message')
    args = parser.parse_args(argv)
    try:
        reader = BagReader(args.bag_dir)
        types = reader.topics()
        counts: Counter = Counter(m.topic for m in reader.messages(decode=args.decode))
    except (BagError, OSError) as exc:
        print(f'bag_info: error: {exc}', file=sys.stderr)
        return 1
    print(f'{args.bag_dir}: {len(reader.files)} file(s), {sum(counts.values())} messages')
    for topic in sorted(types):
        print(f'  {topic} {types[topic]} {counts.get(topic, 0)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

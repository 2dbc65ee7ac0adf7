"""Parameter tables of docs/interfaces.md, generated from each node's PARAMETERS table.

`python -m rehab_scenarios.docgen` rewrites the blocks between
`<!-- params:PACKAGE/EXECUTABLE -->` and `<!-- /params -->`; a test fails when the page is stale.
"""
from __future__ import annotations

import importlib
from pathlib import Path
import re
import sys

BLOCK = re.compile(r'(<!-- params:(\w+)/(\w+) -->\n)(.*?)(<!-- /params -->)', re.S)


def table(package: str, executable: str) -> str:
    """Markdown table of one node's PARAMETERS."""
    specs = importlib.import_module(f'{package}.nodes.{executable}').PARAMETERS
    rows = ['| parameter | default | range | live | description |', '|---|---|---|---|---|']
    for s in specs:
        rng = f'[{s.min}, {s.max}]' if s.min is not None else (' \\| '.join(s.choices) if s.choices else '')
        rows.append(f'| `{s.name}` | `{s.default}` | {rng} | {"no" if s.read_only else "yes"} | {s.description} |')
    return '\n'.join(rows) + '\n'


def render(text: str) -> str:
    """The page with every parameter block regenerated."""
    return BLOCK.sub(lambda m: m.group(1) + table(m.group(2), m.group(3)) + m.group(5), text)


def main() -> int:
    """Entry point (`ros2 run` executable)."""
    path = Path(__file__).resolve().parents[3] / 'docs' / 'interfaces.md'
    path.write_text(render(path.read_text()))
    return 0


if __name__ == '__main__':
    sys.exit(main())

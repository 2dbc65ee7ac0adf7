"""Run ``tools/mcap_check`` (Foxglove's Go MCAP library, built by scripts/setup) over MCAP files.

A second, independent reader next to doctor.py (Python ``mcap``): what the two agree on is not
a quirk shared by our writer and one parser.
"""
from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
from typing import Iterable, List, Optional


def mcap_check_exe() -> Path:
    """Where scripts/setup puts the binary: ``$REHAB_WS/tools/mcap_check`` (ros_ws/ of this checkout)."""
    ws = os.environ.get('REHAB_WS') or str(Path(__file__).resolve().parents[4] / 'ros_ws')
    return Path(ws) / 'tools' / 'mcap_check'


def find_mcap_check() -> Optional[Path]:
    """The built binary; None when it is absent and ``go`` is not on PATH (it cannot be built here).

    Raises FileNotFoundError when ``go`` is on PATH but the binary is absent (scripts/setup failed to build it).
    """
    exe = mcap_check_exe()
    if os.access(exe, os.X_OK):
        return exe
    if shutil.which('go') is None:
        return None
    raise FileNotFoundError(f'{exe} missing although go is on PATH: run scripts/setup (see its [setup] lines)')


def mcap_check(paths: Iterable[Path], timeout_s: float = 120.0) -> Optional[List[str]]:
    """Problem lines ``FILE: problem`` for ``paths`` ([] = every file ok); None as find_mcap_check."""
    exe = find_mcap_check()
    if exe is None:
        return None
    files = [str(p) for p in paths]
    if not files:
        raise ValueError('mcap_check: no files given')
    res = subprocess.run([str(exe), *files], capture_output=True, text=True, timeout=timeout_s)
    problems = [line for line in res.stdout.splitlines() if line and ': ok (' not in line]
    if res.returncode != 0 and not problems:
        problems = [f'mcap_check exit {res.returncode}: {res.stderr.strip()}']
    if res.returncode == 0 and problems:
        problems.append('mcap_check exit 0 despite the lines above')
    return problems

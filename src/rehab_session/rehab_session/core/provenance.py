"""Where a session's code came from: the git commit of the checkout the recorder runs in.

Pure except for running ``git`` (no ROS). Looks in the working directory first, then in the
folder of this file (a colcon ``--symlink-install`` resolves into the source checkout); outside
any git checkout, or without git, the commit is ``'unknown'`` (our choice, documented in the
recorder's metadata records).
"""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
from typing import Dict, Optional, Sequence

UNKNOWN = 'unknown'


def _git(args: Sequence[str], cwd: Path, timeout_s: float) -> Optional[str]:
    try:
        r = subprocess.run(['git', *args], cwd=cwd, capture_output=True, text=True, timeout=timeout_s)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 else None


def git_info(dirs: Optional[Sequence[Path]] = None, timeout_s: float = 2.0) -> Dict[str, str]:
    """Return ``{'git_commit': sha or 'unknown', 'git_dirty': 'true'|'false'|'unknown'}``.

    Args:
        dirs: folders to try in order (default: working directory, then this file's folder).
        timeout_s: limit per git call, s.
    """
    search = list(dirs) if dirs is not None else [Path(os.getcwd()), Path(__file__).resolve().parent]
    for d in search:
        if not Path(d).is_dir():
            continue
        sha = _git(['rev-parse', 'HEAD'], Path(d), timeout_s)
        if sha:
            status = _git(['status', '--porcelain', '--untracked-files=no'], Path(d), timeout_s)
            dirty = UNKNOWN if status is None else str(bool(status)).lower()
            return {'git_commit': sha, 'git_dirty': dirty}
    return {'git_commit': UNKNOWN, 'git_dirty': UNKNOWN}

"""Linters as a test: ruff (pycodestyle, pyflakes, isort, pep257 basics) over all of src/."""
from pathlib import Path
import shutil
import subprocess

ROOT = Path(__file__).resolve().parents[3]


def test_ruff_is_clean():
    ruff = shutil.which('ruff')
    assert ruff, 'ruff missing: scripts/setup installs it from scripts/requirements.txt'
    result = subprocess.run([ruff, 'check', '--output-format', 'concise', 'src'], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-4000:]


def test_cores_import_no_ros():
    """Style point 1: nothing under a core/ folder imports rclpy or a message package."""
    offenders = []
    for path in ROOT.glob('src/*/*/core/*.py'):
        for line in path.read_text().splitlines():
            words = line.split()
            if words[:1] in (['import'], ['from']) and len(words) > 1 and \
                    (words[1].startswith('rclpy') or words[1].split('.')[0].endswith('_msgs')):
                offenders.append(f'{path.relative_to(ROOT)}: {line.strip()}')
    assert offenders == []

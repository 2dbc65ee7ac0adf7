"""scripts/scenario sea_bandwidth end to end (real processes, lockstep; ~2 min wall here).

Spec SEA-T7: restrained joint, thesis gains, v = 4 Nm/(rad/s): 14.6 +- 1.5 Hz, -111 +- 10 deg.
"""
import json

import pytest

from rehab_common.testing.ros_graph import isolated_domain
from rehab_scenarios.runner import main


def test_sea_bandwidth_reproduces_the_linear_model(tmp_path, monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', isolated_domain())
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    assert main(['sea_bandwidth', '--out', str(tmp_path / 'run')]) == 0
    m = json.loads((tmp_path / 'run' / 'metrics.json').read_text())
    print(f"sea_bandwidth: {m['bandwidth_hz']:.2f} Hz, {m['phase_at_bandwidth_deg']:.1f} deg, "
          f"RTF {m['real_time_factor']}")
    assert m['bandwidth_hz'] == pytest.approx(14.6, abs=1.5)
    assert m['phase_at_bandwidth_deg'] == pytest.approx(-111.0, abs=10.0)
    assert m['deadline_misses'] == 0

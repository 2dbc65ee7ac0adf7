"""docs/interfaces.md is the integrator's contract: its parameter tables match the nodes' tables."""
from pathlib import Path

from rehab_scenarios.docgen import render

PAGE = Path(__file__).resolve().parents[3] / 'docs' / 'interfaces.md'


def test_parameter_tables_are_current():
    text = PAGE.read_text()
    assert '<!-- params:rehab_sim/knee_sim -->' in text
    assert render(text) == text, 'docs/interfaces.md is stale: run python -m rehab_scenarios.docgen'

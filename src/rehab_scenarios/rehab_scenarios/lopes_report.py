"""Analyses of the LOPES scenarios: bag folder → metrics dict (+ plots)."""
from __future__ import annotations

from typing import Callable, Dict

LOPES_ANALYSES: Dict[str, Callable] = {}

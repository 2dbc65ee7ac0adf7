"""CLI: exact passivity analysis of an SEA force loop (eq. 2.8) or impedance loop (Fig. 2.4).

Usage: scripts/passivity --K 155 --JA 0.13 --Pi 5 --Ii 1.67 --Po 0.8 --Io 0.27
       [--Do D --T T --Td TD --v FRICTION] [--P STIFFNESS] [--Je INERTIA]
Omitted flags are 0. Without --P the force loop is analysed, with it the impedance
loop. Prints one JSON line (see ``PassivityReport.to_dict`` plus the thesis's
sufficient tests and the force bandwidth) and exits 0; bad input prints one
``passivity: error: ...`` line to stderr and exits 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from rehab_control.core.passivity import validate_gains
from rehab_control.core.passivity_formulas import coefficients_2_10
from rehab_control.core.sea_bandwidth import force_bandwidth
from rehab_control.core.sea_linear import CascadeGains, SeaPlant

_FLAGS = {  # flag: (dataclass field, help)
    "K": ("stiffness_nm_rad", "spring stiffness K, Nm/rad"),
    "JA": ("motor_inertia_kg_m2", "reflected motor inertia J_A, kg m^2"),
    "v": ("friction_nm_s_rad", "motor viscous friction v, Nm s/rad"),
    "Je": ("load_inertia_kg_m2", "load-side inertia J_e, kg m^2"),
    "Pi": ("p_i", "inner velocity P gain, Nm/(rad/s)"),
    "Ii": ("i_i", "inner velocity I gain, Nm/rad"),
    "Po": ("p_o", "outer torque P gain, (rad/s)/Nm"),
    "Io": ("i_o", "outer torque I gain, (rad/s)/(Nm s)"),
    "Do": ("d_o", "outer torque D gain, rad/Nm"),
    "T": ("t_s", "D-term filter time constant T, s"),
    "Td": ("td_s", "motor-velocity filter time constant T_d, s"),
}
_PLANT = ("K", "JA", "v", "Je")


class _CliError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise _CliError(message)


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def _parser() -> _Parser:
    p = _Parser(prog="passivity", description=__doc__.splitlines()[0], allow_abbrev=False)
    for flag, (_, help_) in _FLAGS.items():
        p.add_argument(f"--{flag}", type=_finite, default=0.0, metavar="X", help=help_)
    p.add_argument("--P", type=_finite, default=None, metavar="X",
                   help="virtual stiffness P, Nm/rad (selects the impedance loop)")
    return p


def run(argv: list[str] | None) -> dict:
    """Parse argv and return the JSON-ready result (raises _CliError/ValueError)."""
    args = _parser().parse_args(argv)
    vals = {flag: getattr(args, flag) for flag in _FLAGS}
    plant = SeaPlant(**{_FLAGS[f][0]: vals[f] for f in _PLANT})
    gains = CascadeGains(**{_FLAGS[f][0]: vals[f] for f in _FLAGS if f not in _PLANT})
    report = validate_gains(plant, gains, args.P)
    out = report.to_dict()
    if args.P is None and plant.friction_nm_s_rad == 0.0:
        coeffs = coefficients_2_10(plant, gains)
        out["coefficients_2_10"] = list(coeffs)
        out["sufficient_2_10"] = all(c >= 0 for c in coeffs)
    else:
        out["coefficients_2_10"] = out["sufficient_2_10"] = None  # (2.10) is for v = 0, P = 0
    bw = force_bandwidth(plant, gains)
    out["force_bandwidth_hz"] = bw.bandwidth_hz
    out["phase_at_bandwidth_deg"] = bw.phase_at_bandwidth_deg
    out["inputs"] = {**vals, "P": args.P}
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    try:
        out = run(argv)
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    except (_CliError, ValueError) as exc:
        msg = str(exc).replace("\n", " ")
        for flag, (name, _) in _FLAGS.items():
            if msg.startswith(name + " "):
                msg = f"--{flag} ({msg})"
        print(f"passivity: error: {msg}", file=sys.stderr)
        return 2
    print(json.dumps(out, allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())

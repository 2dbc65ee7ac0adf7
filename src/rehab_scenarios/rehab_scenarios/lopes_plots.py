"""PNG plots of the LOPES scenarios (matplotlib, no display).

- sea_bandwidth: Bode magnitude and phase of tau_L/tau_L,ref with the -3 dB point (spec SEA-T7).
- lopes_impedance(_above): joint angle and reference vs time, with the stiffness and the bound.
- lopes_zero_torque: SEA spring (interaction) torque and cuff torque per leg joint over the gait.
- lopes_vmc: the assisted ankle's height vs its normal pattern, and the vertical VMC force.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, out_dir: Path, name: str) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    for a in fig.axes:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    path = out_dir / name
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_bandwidth(metrics: Dict, out_dir: Path) -> Path:
    """Bode plot from the metrics' FRF lines; marks the -3 dB bandwidth and its phase."""
    f, gain, phase = (np.asarray(metrics[k]) for k in ('frf_freqs_hz', 'frf_gain_db', 'frf_phase_deg'))
    bw, ph = metrics['bandwidth_hz'], metrics['phase_at_bandwidth_deg']
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    ax[0].semilogx(f, gain, 'o-', ms=3, label=f"{metrics.get('joint', '')} tau_L / tau_L,ref")
    ax[0].axhline(-3.0, color='grey', ls='--', label='-3 dB')
    ax[1].semilogx(f, phase, 'o-', ms=3)
    for a in ax:
        a.axvline(bw, color='C3', ls=':', label=f'bandwidth {bw:.2f} Hz')
    ax[1].plot([bw], [ph], 'C3s', label=f'phase {ph:.1f} deg')
    ax[0].set_ylabel('magnitude [dB]')
    ax[1].set_ylabel('phase [deg]')
    ax[1].set_xlabel('frequency [Hz]')
    ax[0].set_title('SEA force loop, joint restrained (thesis §2.4.1; linear model 14.6 Hz, -111 deg)')
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    return _save(fig, out_dir, 'sea_bandwidth.png')


def plot_impedance(t_s: np.ndarray, angle_rad: np.ndarray, angle_ref_rad: np.ndarray, joint: str,
                   stiffness_nm_rad: float, bound_nm_rad: float, out_dir: Path) -> Path:
    """Joint angle and its reference vs time; the title says below or above the bound."""
    side = 'above' if stiffness_nm_rad > bound_nm_rad else 'below'
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(t_s, angle_rad, label=f'{joint} angle')
    ax[0].plot(t_s, angle_ref_rad, '--', label='reference')
    ax[0].set_ylabel('angle [rad]')
    ax[0].set_title(f'Impedance P = {stiffness_nm_rad:.1f} Nm/rad, {side} the {bound_nm_rad:g} Nm/rad bound')
    ax[0].legend(fontsize=8)
    ax[1].plot(t_s, angle_rad - angle_ref_rad, color='C2')
    ax[1].set_ylabel('deviation [rad]')
    ax[1].set_xlabel('simulated time [s]')
    return _save(fig, out_dir, f'impedance_{side}.png')


def plot_zero_torque(t_s: np.ndarray, spring_nm: np.ndarray, joints: Sequence[str], out_dir: Path,
                     t_cuff_s: np.ndarray = None, cuff_nm: np.ndarray = None) -> Path:
    """One panel per leg joint: SEA spring (interaction) torque and, if given, the cuff torque."""
    fig, ax = plt.subplots(len(joints), 1, figsize=(9, 1.8 * len(joints) + 1), sharex=True)
    for k, joint in enumerate(joints):
        ax[k].plot(t_s, spring_nm[:, k], label='SEA spring torque')
        if cuff_nm is not None:
            ax[k].plot(t_cuff_s, cuff_nm[:, k], alpha=0.6, label='cuff torque (wearer)')
        ax[k].set_ylabel(f'{joint}\n[N·m]', fontsize=8)
    ax[0].set_title('Zero-torque mode while the wearer walks (thesis §2.4.1: peaks ~5 Nm)')
    ax[0].legend(fontsize=8, loc='upper right')
    ax[-1].set_xlabel('simulated time [s]')
    return _save(fig, out_dir, 'zero_torque.png')


def plot_vmc(t_s: np.ndarray, ankle_z_m: np.ndarray, normal_z_m: np.ndarray, force_z_n: np.ndarray, leg: str,
             stiffness_n_m: float, out_dir: Path) -> Path:
    """Ankle height (relative to the hip) of the VMC leg and of the normal pattern; vertical force."""
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(t_s, ankle_z_m, label=f'{leg} ankle (exoskeleton)')
    ax[0].plot(t_s, normal_z_m, '--', label='normal pattern')
    ax[0].set_ylabel('ankle z rel. hip [m]')
    ax[0].set_title(f'VMC step-height spring {stiffness_n_m:g} N/m on the {leg} leg (thesis §2.3.3, App. B)')
    ax[0].legend(fontsize=8)
    ax[1].plot(t_s, force_z_n, color='C2', label='F_z = (J^T)^-1 tau_ref')
    ax[1].set_ylabel('vertical force [N]')
    ax[1].set_xlabel('simulated time [s]')
    ax[1].legend(fontsize=8)
    return _save(fig, out_dir, 'vmc.png')

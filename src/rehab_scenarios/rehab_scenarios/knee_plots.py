"""PNG plots of a knee_assist session (matplotlib, no display)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from rehab_scenarios.knee_metrics import KneeSeries  # noqa: E402


def plot_knee_session(s: KneeSeries, out_dir: Path) -> Path:
    """One figure, four panels: angle and estimate, frequency, torques, interaction force."""
    out_dir.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    ax[0].plot(s.t_state, s.angle_rad, label='knee angle')
    ax[0].plot(s.t_osc, s.estimated_angle_rad, '--', label='oscillator estimate')
    ax[0].set_ylabel('angle [rad]')
    ax[1].plot(s.t_truth, s.true_frequency_rad_s, label='true movement frequency')
    ax[1].plot(s.t_osc, s.frequency_rad_s, label='learned frequency ω')
    ax[1].set_ylabel('frequency [rad/s]')
    ax[2].plot(s.t_truth, s.human_torque_nm, label='wearer torque (ground truth)')
    ax[2].plot(s.t_terms, s.assist_torque_nm, label='assistance torque')
    ax[2].plot(s.t_terms, s.total_torque_nm, alpha=0.5, label='orthosis command')
    ax[2].set_ylabel('torque [N·m]')
    ax[3].plot(s.t_state, s.force_n, label='interaction force (measured)')
    ax[3].set_ylabel('force [N]')
    ax[3].set_xlabel('simulated time [s]')
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc='upper right', fontsize=8)
    fig.tight_layout()
    path = out_dir / 'knee_assist.png'
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path

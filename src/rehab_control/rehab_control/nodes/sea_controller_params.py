"""sea_torque_controller's parameter table and its mapping to the core (no node here).

PARAMETERS is the one table the node declares (and docs/interfaces.md is generated from);
`controller_config` maps it to SeaControllerConfig, `gain_check` to the passivity verdict of the
force loop (thesis §2.2.2) that refuses a non-passive set unless overridden.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

from rehab_common.ros.params import ParamSpec
from rehab_control.core.sea_controller import lopes_controller_config
from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_linear import CascadeGains
from rehab_control.nodes.sea_messages import LOPES_JOINTS

PELVIS_P_O_SCALE = 155.0 / 7960.0   # pelvis P_o = rotary P_o * K_rot/K_pelvis (assumed, core doc)
PARAMETERS = (
    ParamSpec('joint_names', list(LOPES_JOINTS), 'actuated joints, sea_params order [-]', read_only=True),
    ParamSpec('sync', 'exact', 'state/SEA-state pairing: exact stamps (lockstep) or latest',
              choices=('exact', 'latest'), read_only=True),
    ParamSpec('reference_sync', 'latest', 'reference pairing: exact stamp (lockstep, a reference per state; '
              'needs sync exact) or latest at or before the state', choices=('exact', 'latest'), read_only=True),
    ParamSpec('sea_state_timeout_s', 0.05, 'SEA state older than this is stale -> MODE_OFF [s]', 1e-3, 1.0),
    ParamSpec('reference_timeout_s', 0.05, 'reference older than this -> zero torque [s]', 1e-3, 10.0),
    ParamSpec('gains.p_o', 0.8, 'outer P_o of eq. (2.5), rotary joints [(rad/s)/(N*m)]', 0.0, 10.0),
    ParamSpec('gains.i_o', 0.8 / 3.0, 'outer I_o of eq. (2.5), thesis §2.4.1: P_o/3 [(rad/s)/(N*m*s)]', 0.0, 10.0),
    ParamSpec('gains.d_o', 0.0, 'outer D_o of eq. (2.5) [rad/(N*m)]', 0.0, 1.0),
    ParamSpec('gains.t_s', 0.005, 'D_o filter time constant T of eq. (2.5) [s]', 0.0, 1.0),
    ParamSpec('drive.p_i', 5.0, "drive's inner P_i of eq. (2.5), for the passivity check [N*m*s/rad]", 0.0, 100.0),
    ParamSpec('drive.i_i', 5.0 / 3.0, "drive's inner I_i of eq. (2.5), for the check [N*m/rad]", 0.0, 100.0),
    ParamSpec('drive.td_s', 0.0, 'motor-velocity filter T_d of eq. (2.7), for the check [s]', 0.0, 1.0),
    ParamSpec('plant.spring_stiffness_nm_rad', [155.0, 252.7], 'K values checked, Table A.2 [N*m/rad]',
              read_only=True),
    ParamSpec('plant.motor_inertia_kg_m2', 0.13, 'J_A of eq. (2.3), Table A.2 [kg*m^2]', 1e-4, 10.0, read_only=True),
    ParamSpec('plant.friction_nm_s_rad', 0.0, 'motor friction v assumed by the check (0 = worst) [N*m*s/rad]',
              0.0, 100.0),
    ParamSpec('max_stiffness_nm_rad', 155.0, 'impedance P clamp, hip/knee (= K, LOPES-6; others scaled) '
              '[N*m/rad]', 0.0, 2000.0, read_only=True),
    ParamSpec('allow_non_passive', False, 'accept non-passive gains (logged override, thesis §2.5) [-]'),
    ParamSpec('torque_ref_limit_nm', 40.0, '|tau_L,ref| clamp, rotary joints (assumed) [N*m]', 0.1, 200.0,
              read_only=True),
    ParamSpec('motor_velocity_limit_rad_s', 14.0, '|w_A,ref| clamp, rotary joints (assumed) [rad/s]', 0.1, 100.0,
              read_only=True),
)


def timeouts_ns(v: Dict[str, Any]) -> Dict[str, int]:
    """Staleness limits of the SEA state and the reference [ns]."""
    return {'sea': int(v['sea_state_timeout_s'] * 1e9), 'reference': int(v['reference_timeout_s'] * 1e9)}


def gains_of(v: Dict[str, Any]) -> CascadeGains:
    """Parameters -> the cascade gains of eq. (2.5) checked for passivity."""
    return CascadeGains(p_i=v['drive.p_i'], i_i=v['drive.i_i'], p_o=v['gains.p_o'], i_o=v['gains.i_o'],
                        d_o=v['gains.d_o'], t_s=v['gains.t_s'], td_s=v['drive.td_s'])


def controller_config(v: Dict[str, Any]):
    """Parameters -> SeaControllerConfig (pelvis gains and limits scaled as in the core)."""
    if list(v['joint_names']) != list(LOPES_JOINTS):
        raise ValueError(f"joint_names: must be {list(LOPES_JOINTS)}, got {list(v['joint_names'])}")
    s = PELVIS_P_O_SCALE
    t_scale = v['torque_ref_limit_nm'] / 40.0
    w_scale = v['motor_velocity_limit_rad_s'] / 14.0
    base = lopes_controller_config()
    return lopes_controller_config(
        p_o_rad_s_per_nm=(v['gains.p_o'] * s,) * 2 + (v['gains.p_o'],) * 6,
        i_o_rad_s_per_nm_s=(v['gains.i_o'] * s,) * 2 + (v['gains.i_o'],) * 6,
        d_o_rad_per_nm=(v['gains.d_o'] * s,) * 2 + (v['gains.d_o'],) * 6, d_filter_s=v['gains.t_s'],
        max_stiffness_nm_per_rad=tuple(v['max_stiffness_nm_rad'] / 155.0 * x for x in base.max_stiffness_nm_per_rad),
        torque_ref_limit_nm=tuple(t_scale * x for x in base.torque_ref_limit_nm),
        motor_velocity_limit_rad_s=tuple(w_scale * x for x in base.motor_velocity_limit_rad_s))


def gain_check(v: Dict[str, Any]):
    """Passivity verdict of the force loop with these gains (thesis §2.2.2)."""
    return check_gains(gains_of(v), v['plant.spring_stiffness_nm_rad'], v['plant.motor_inertia_kg_m2'],
                       v['plant.friction_nm_s_rad'], None, v['allow_non_passive'])


def config_problem(v: Dict[str, Any]) -> Optional[str]:
    """Why the parameter set is refused (range, config rules, passivity), or None."""
    if v['reference_sync'] == 'exact' and v['sync'] != 'exact':
        return 'reference_sync: exact pairing needs sync:=exact'
    try:
        controller_config(v)
        check = gain_check(v)
    except ValueError as err:
        return str(err)
    return None if check.accepted else ('gains: not passive (set allow_non_passive:=true to override): '
                                        + check.reason)

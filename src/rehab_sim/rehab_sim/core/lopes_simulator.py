"""MuJoCo simulator of the LOPES exoskeleton (9 DoFs, 8 SEAs) with a walking wearer.

Exoskeleton: the shared URDF (rehab_description/urdf/lopes.urdf, thesis App. A, Table A.1) is
loaded with mujoco.MjSpec, the same file the controllers give to Pinocchio. Every actuated DoF
is a series elastic actuator, thesis eq. (2.3), J_A w_A' = tau_A - v w_A - K (phi_A - phi_L),
with the drive's inner PI motor-velocity loop (eq. (2.5)/(2.7), T_d = 0, "in the PWM",
§2.4.1) taking motor-velocity references at 1 kHz: rehab_sim.core.sea_plant.SeaPlant. The
passive pelvis_vertical DoF carries the body-weight support force (see lopes_sim_config).

Wearer (ASSUMED model, see lopes_sim_config and lopes_gait): the torso is welded to the pelvis
frame (it moves with the pelvis translations and is carried by the body-weight support); each
leg is a second kinematic chain (ab/ad, hip flexion, knee hinges on the exoskeleton's axes,
Winter segment masses), coupled joint by joint to the exoskeleton through a cuff, a fixed MuJoCo
tendon (length q_wearer - q_exo) with stiffness and damping. Voluntary joint torques come from a
PD gait controller with own-leg gravity/Coriolis feed-forward tracking NormalGait at the set
walking speed, scaled per leg by (1 - weakness). Cuff (interaction) torque on the exoskeleton
joint, positive towards +q: tau_c = k_c (q_w - q_e) + c_c (q_w' - q_e').

NOT modelled: treadmill ground contact (there is no foot/ground contact at all: the legs swing
in the air, so stance-phase loads are absent and the pelvis is held up by the support force
alone), the pelvis harness compliance and the wearer's pelvis forces. Optional, OFF by default
(spec SEA-P4, NOT from the source; the thesis's analysis neglects them too): Bowden-cable
friction / stick-slip, backlash and elasticity and the spring-pair pretension loss of the six
rotary leg SEAs (lopes_sim_config, sea_config below); the pelvis SEAs stay ideal.

Stepping: one tick = config.timestep_s (1 ms). Per tick: (1) the SEA drive reference is chosen
per joint (MODE_MOTOR_VELOCITY value, or for MODE_OFF omega_ref = q' - r (phi_A - phi_L));
(2) SeaPlant advances 1 ms in 10 substeps with the joint angle ramped from the MuJoCo state
(q + q' t); (3) its end-of-tick spring torque K (phi_A - phi_L) goes into qfrc_applied of the
exoskeleton joint, the wearer torques into the wearer joints, the support force into
pelvis_vertical; (4) mj_step1/mj_step2 (Euler, semi-implicit, cuff damping implicit). The
coupling is staggered (motor first with the old load angle, then the load with the new spring
torque), like semi-implicit Euler. It is stable while omega h << 2 for the fastest mode: the
stiffest loop is the cuff on the wearer shank (800 Nm/rad on ~0.3 kg m^2 -> ~50 rad/s) and the
SEAs give sqrt(K (1/J_A + 1/J_load)) <= ~60 rad/s (155 Nm/rad, J_A 0.13, exo shank 0.13 kg m^2;
ab/ad 253 Nm/rad on the whole leg), so omega h <= 0.06 at 1 ms. test_lopes_sim_core checks the
energy of the undriven system does not grow.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
from typing import Optional, Tuple

import mujoco
import numpy as np

from .lopes_command import LopesCommand, off_command
from .lopes_gait import NormalGait
from .lopes_sim_config import LopesSimConfig
from .sea_params import LOPES_JOINT_NAMES, SeaPlantConfig, lopes_joint_params
from .sea_plant import SeaPlant

#: the 9 exoskeleton joints in URDF (and /joint_states) order.
EXO_JOINT_NAMES: Tuple[str, ...] = (
    'pelvis_forward', 'pelvis_sideways', 'pelvis_vertical',
    'left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
    'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion')
PASSIVE_JOINT = 'pelvis_vertical'
#: the 8 SEA joints (SeaPlant order, rehab_sim.core.sea_params).
ACTUATED_JOINT_NAMES: Tuple[str, ...] = LOPES_JOINT_NAMES
#: the 6 leg joints with a cuff and a wearer joint (gait order: left, right).
LEG_JOINT_NAMES: Tuple[str, ...] = EXO_JOINT_NAMES[3:]
_LEG_BODIES = ('hip_abduction_link', 'thigh', 'shank')


def wearer_joint(exo_joint: str) -> str:
    """Name of the wearer's joint coupled to an exoskeleton leg joint."""
    return 'wearer_' + exo_joint


@dataclass
class LopesSimState:
    """Simulator state, updated in place after every step (copy what you keep). Units in names."""

    time_s: float = 0.0
    joint_position: np.ndarray = field(default_factory=lambda: np.zeros(9))      # rad or m, EXO order
    joint_velocity: np.ndarray = field(default_factory=lambda: np.zeros(9))      # rad/s or m/s
    joint_effort: np.ndarray = field(default_factory=lambda: np.zeros(9))        # spring torque Nm (N), 0 passive
    motor_angle_rad: np.ndarray = field(default_factory=lambda: np.zeros(8))     # phi_A, ACTUATED order
    motor_velocity_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(8))
    spring_deflection_rad: np.ndarray = field(default_factory=lambda: np.zeros(8))
    spring_torque_nm: np.ndarray = field(default_factory=lambda: np.zeros(8))    # tau_L = K (phi_A - phi_L)
    motor_torque_nm: np.ndarray = field(default_factory=lambda: np.zeros(8))     # tau_A (drive output)
    motor_velocity_ref_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(8))
    torque_saturated: np.ndarray = field(default_factory=lambda: np.zeros(8, dtype=bool))  # any tick of the step
    saturated_ticks: int = 0                     # ticks of the last step with any drive torque saturated
    cuff_torque_nm: np.ndarray = field(default_factory=lambda: np.zeros(6))      # LEG order
    wearer_position_rad: np.ndarray = field(default_factory=lambda: np.zeros(6))
    wearer_velocity_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(6))
    voluntary_torque_nm: np.ndarray = field(default_factory=lambda: np.zeros(6))
    desired_position_rad: np.ndarray = field(default_factory=lambda: np.zeros(6))
    desired_velocity_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(6))
    gait_phase_rad: float = 0.0                  # left-leg phase, 0 = left heel strike
    gait_frequency_rad_s: float = 0.0
    support_force_n: float = 0.0                 # body-weight support on pelvis_vertical


def _load_spec(urdf_path: str) -> mujoco.MjSpec:
    try:
        spec = mujoco.MjSpec.from_file(str(urdf_path))
    except Exception as err:  # mujoco raises ValueError for parse errors, others for I/O
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise ValueError(f'urdf_path: cannot load {urdf_path!r}: {first}') from None
    for name in EXO_JOINT_NAMES:
        if spec.joint(name) is None:
            raise ValueError(f'urdf_path: {urdf_path!r} has no joint {name!r} (not the LOPES URDF)')
    return spec


def _add_wearer(spec: mujoco.MjSpec, c: LopesSimConfig) -> None:
    """Torso welded to the pelvis, two wearer legs mirroring the exoskeleton chains, six cuffs."""
    mass = c.wearer_mass_kg
    torso = spec.body('pelvis').add_body(name='wearer_torso', pos=[0, 0, 0.3])
    torso.mass, torso.inertia = 0.678 * mass, [1.0, 1.0, 0.3]
    for side in ('left', 'right'):
        parent = spec.body('pelvis')
        lengths = []
        for kind, exo_joint in zip(_LEG_BODIES, [f'{side}_{j}' for j in ('hip_abduction', 'hip_flexion',
                                                                      'knee_flexion')]):
            exo_body = spec.body(f'{side}_{kind}')
            if exo_body is None:
                raise ValueError(f'urdf_path: no body {side}_{kind!r} (not the LOPES URDF)')
            body = parent.add_body(name=f'wearer_{side}_{kind}', pos=list(exo_body.pos),
                                   quat=list(exo_body.quat))
            if kind == 'hip_abduction_link':
                body.mass, body.inertia = 0.05, [1e-4, 1e-4, 1e-4]
            elif kind == 'thigh':
                m_s, length, com, rho = 0.100 * mass, 0.43, 0.433, 0.323
            else:
                m_s, length, com, rho = 0.061 * mass, 0.37, 0.606, 0.416
            if kind != 'hip_abduction_link':
                i_c = m_s * (rho * length) ** 2
                body.mass, body.ipos, body.inertia = m_s, [0, 0, -com * length], [i_c, i_c, 0.1 * i_c]
                lengths.append(length)
            ej = spec.joint(exo_joint)
            body.add_joint(name=wearer_joint(exo_joint), type=mujoco.mjtJoint.mjJNT_HINGE,
                           axis=list(ej.axis), range=list(ej.range),
                           limited=mujoco.mjtLimited.mjLIMITED_TRUE)
            tendon = spec.add_tendon(name=f'cuff_{exo_joint}', stiffness=c.cuff_stiffness_nm_rad,
                                     damping=c.cuff_damping_nms_rad)
            tendon.springlength = [0.0, 0.0]
            tendon.wrap_joint(wearer_joint(exo_joint), 1.0)
            tendon.wrap_joint(exo_joint, -1.0)
            parent = body


def build_lopes_model(urdf_path: str, config: LopesSimConfig) -> mujoco.MjModel:
    """The LOPES URDF plus (if config.wearer_enabled) the wearer, compiled for MuJoCo.

    Raises:
        ValueError: 'urdf_path: ...' when the file is missing, malformed or not the LOPES URDF.
    """
    spec = _load_spec(urdf_path)
    if config.wearer_enabled:
        _add_wearer(spec, config)
    spec.option.timestep = config.timestep_s
    spec.option.gravity = [0.0, 0.0, -config.gravity_m_s2]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    try:
        return spec.compile()
    except Exception as err:
        raise ValueError(f'urdf_path: {urdf_path!r} does not compile in MuJoCo: {err}') from None


def sea_config(c: LopesSimConfig) -> SeaPlantConfig:
    """SeaPlant parameters of the 8 LOPES SEAs (Table A.2 via lopes_joint_params) with overrides.

    Rotary joints take viscous friction, hip/knee stiffness, the motor limits and the drive PI
    (P_i, I_i of thesis eq. (2.5)) from c; the pelvis SEAs keep lopes_joint_params' m_A/J_A
    scaling of friction, limits and drive gains. The drive's velocity filter T_d (eq. (2.7))
    goes unscaled into all 8 SEAs. The SEA-P4 transmission (c's 0 = off) goes
    into the six rotary SEAs only (preload torque T_p -> slack deflection d_0 = T_p/K).
    """
    base = lopes_joint_params(viscous_scale=c.viscous_friction_nms_rad / 4.0)
    joints = []
    for name, p in zip(ACTUATED_JOINT_NAMES, base):
        r = p.motor_inertia_kg_m2 / 0.13
        p = dataclasses.replace(p, motor_torque_limit_nm=c.motor_torque_limit_nm * r,
                                motor_velocity_limit_rad_s=c.motor_velocity_limit_rad_s / r,
                                drive_p_nm_s_per_rad=c.drive_p_nms_rad * r, drive_i_nm_per_rad=c.drive_i_nm_rad * r,
                                drive_velocity_filter_s=c.drive_velocity_filter_s)
        if name.endswith(('hip_flexion', 'knee_flexion')):
            p = dataclasses.replace(p, spring_stiffness_nm_per_rad=c.hip_knee_stiffness_nm_rad)
        if not name.startswith('pelvis'):
            preload = c.spring_preload_torque_nm / p.spring_stiffness_nm_per_rad
            p = dataclasses.replace(
                p, coulomb_friction_nm=c.coulomb_friction_nm, static_friction_nm=c.static_friction_nm,
                backlash_rad=c.backlash_rad,
                cable_stiffness_nm_per_rad=c.cable_stiffness_nm_rad or math.inf,
                spring_preload_deflection_rad=preload or math.inf)
        joints.append(p)
    return SeaPlantConfig(joints=tuple(joints), substep_s=c.drive_substep_s)


class LopesSimulator:
    """LOPES + wearer, stepped in ticks of config.timestep_s (thesis eq. (2.3), (2.5); App. A)."""

    def __init__(self, config: LopesSimConfig, urdf_path: str, seed: int = 0) -> None:
        self.config = config
        self.urdf_path = str(urdf_path)
        self._seed = int(seed)
        self.model = build_lopes_model(self.urdf_path, config)
        self.data = mujoco.MjData(self.model)
        m = self.model

        def jid(name: str) -> int:
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

        self._q_exo = np.array([m.jnt_qposadr[jid(j)] for j in EXO_JOINT_NAMES])
        self._v_exo = np.array([m.jnt_dofadr[jid(j)] for j in EXO_JOINT_NAMES])
        self._v_act = np.array([m.jnt_dofadr[jid(j)] for j in ACTUATED_JOINT_NAMES])
        self._q_act = np.array([m.jnt_qposadr[jid(j)] for j in ACTUATED_JOINT_NAMES])
        self._act_in_exo = np.array([EXO_JOINT_NAMES.index(j) for j in ACTUATED_JOINT_NAMES])
        self._v_vert = int(m.jnt_dofadr[jid(PASSIVE_JOINT)])
        self._q_vert = int(m.jnt_qposadr[jid(PASSIVE_JOINT)])
        self._q_leg = np.array([m.jnt_qposadr[jid(j)] for j in LEG_JOINT_NAMES])
        self._v_leg = np.array([m.jnt_dofadr[jid(j)] for j in LEG_JOINT_NAMES])
        if config.wearer_enabled:
            self._q_w = np.array([m.jnt_qposadr[jid(wearer_joint(j))] for j in LEG_JOINT_NAMES])
            self._v_w = np.array([m.jnt_dofadr[jid(wearer_joint(j))] for j in LEG_JOINT_NAMES])
        pelvis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, 'pelvis')
        self.vertical_mass_kg = float(m.body_subtreemass[pelvis])
        self.sea = SeaPlant(sea_config(config))
        self.velocity_limit_rad_s = np.array([j.motor_velocity_limit_rad_s for j in self.sea.config.joints])
        self._limits = np.array([config.wearer_abduction_limit_nm, config.wearer_hip_limit_nm,
                                 config.wearer_knee_limit_nm] * 2)
        self.state = LopesSimState()
        self.reset()

    # -- wearer settings that may change while running -------------------------------------------
    def set_wearer(self, walking_speed_m_s: float, weakness_left: float, weakness_right: float) -> None:
        """Change walking speed (phase stays continuous) and per-leg weakness (0 healthy .. 1 paralysed)."""
        self.config = dataclasses.replace(self.config, walking_speed_m_s=walking_speed_m_s,
                                          weakness_left=weakness_left, weakness_right=weakness_right)
        self.gait.set_speed(walking_speed_m_s)
        self._strength = np.repeat([1.0 - weakness_left, 1.0 - weakness_right], 3)

    def reset(self, seed: Optional[int] = None) -> None:
        """t = 0, at rest; legs (exo and wearer) on the gait pattern's phase-0 posture, springs relaxed.

        Restrained: every exoskeleton joint at 0. Velocities start at 0, so the wearer needs
        about 0.1 s to join the pattern.
        """
        if seed is not None:
            self._seed = int(seed)
        c = self.config
        self.gait = NormalGait(c.walking_speed_m_s, c.stride_time_cv, self._seed)
        self._strength = np.repeat([1.0 - c.weakness_left, 1.0 - c.weakness_right], 3)
        mujoco.mj_resetData(self.model, self.data)
        if not c.restrained:
            self.data.qpos[self._q_leg] = self.gait.desired_rad
            if c.wearer_enabled:
                self.data.qpos[self._q_w] = self.gait.desired_rad
        mujoco.mj_forward(self.model, self.data)
        self.sea.reset(self.data.qpos[self._q_act].copy())
        self._voluntary = np.zeros(6)
        self._update_state(np.zeros(8), np.zeros(8, dtype=bool), 0, 0.0)

    def support_force_n(self) -> float:
        """Body-weight support on pelvis_vertical: f m_v g - k z - c z' (lopes_sim_config), N."""
        c = self.config
        z, zd = self.data.qpos[self._q_vert], self.data.qvel[self._v_vert]
        return (c.bws_fraction * self.vertical_mass_kg * c.gravity_m_s2
                - c.bws_stiffness_n_m * z - c.bws_damping_n_s_m * zd)

    def cuff_torque_nm(self) -> np.ndarray:
        """Interaction torque the wearer applies at each leg joint's cuff, Nm (LEG order)."""
        if not self.config.wearer_enabled:
            return np.zeros(6)
        c, q, v = self.config, self.data.qpos, self.data.qvel
        return (c.cuff_stiffness_nm_rad * (q[self._q_w] - q[self._q_leg])
                + c.cuff_damping_nms_rad * (v[self._v_w] - v[self._v_leg]))

    def step(self, command: Optional[LopesCommand] = None, n_ticks: int = 1) -> None:
        """Advance n_ticks ticks holding `command` (None: every joint MODE_OFF).

        Args:
            command: checked command (rehab_sim.core.lopes_command.parse_command).
            n_ticks: ticks of config.timestep_s.
        """
        cmd = command if command is not None else off_command(8)
        c, m, d = self.config, self.model, self.data
        dt = c.timestep_s
        sat_any = np.zeros(8, dtype=bool)
        sat_ticks = 0
        wref = np.zeros(8)
        f_z = self.state.support_force_n
        lock = np.zeros(8)
        for _ in range(n_ticks):
            if c.restrained:
                q, qd = lock, lock
            else:
                q, qd = d.qpos[self._q_act], d.qvel[self._v_act]   # fancy indexing: copies
            relax = qd - c.off_relax_rate_1_s * self.sea.output.spring_deflection_rad
            np.copyto(wref, np.where(cmd.off, relax, cmd.velocity_ref_rad_s))
            np.clip(wref, -self.velocity_limit_rad_s, self.velocity_limit_rad_s, out=wref)
            out = self.sea.step(dt, wref, q, qd)
            sat_any |= out.torque_saturated
            sat_ticks += bool(out.torque_saturated.any())
            if c.restrained:
                d.time += dt
            else:
                mujoco.mj_step1(m, d)
                d.qfrc_applied[self._v_act] = out.spring_torque_nm
                f_z = self.support_force_n()
                d.qfrc_applied[self._v_vert] = f_z
                if c.wearer_enabled:
                    d.qfrc_applied[self._v_w] = self._wearer_torque()
                mujoco.mj_step2(m, d)
            self.gait.step(dt)
        self._update_state(wref, sat_any, sat_ticks, f_z)

    def _wearer_torque(self) -> np.ndarray:
        """PD gait controller with own-leg bias feed-forward, saturated, scaled by leg strength."""
        c, d, g = self.config, self.data, self.gait
        u = (d.qfrc_bias[self._v_w]
             + c.wearer_kp_nm_rad * (g.desired_rad - d.qpos[self._q_w])
             + c.wearer_kd_nms_rad * (g.desired_velocity_rad_s - d.qvel[self._v_w]))
        np.clip(u, -self._limits, self._limits, out=u)
        u *= self._strength
        self._voluntary = u
        return u

    def _update_state(self, wref: np.ndarray, sat: np.ndarray, sat_ticks: int, f_z: float) -> None:
        s, d, o = self.state, self.data, self.sea.output
        s.time_s = float(d.time)
        if self.config.restrained:
            s.joint_position[:] = 0.0
            s.joint_velocity[:] = 0.0
        else:
            s.joint_position[:] = d.qpos[self._q_exo]
            s.joint_velocity[:] = d.qvel[self._v_exo]
        s.joint_effort[:] = 0.0
        s.joint_effort[self._act_in_exo] = o.spring_torque_nm
        s.motor_angle_rad[:] = o.motor_angle_rad
        s.motor_velocity_rad_s[:] = o.motor_velocity_rad_s
        s.spring_deflection_rad[:] = o.spring_deflection_rad
        s.spring_torque_nm[:] = o.spring_torque_nm
        s.motor_torque_nm[:] = o.motor_torque_nm
        s.motor_velocity_ref_rad_s[:] = wref
        s.torque_saturated[:] = sat
        s.saturated_ticks = sat_ticks
        s.cuff_torque_nm[:] = self.cuff_torque_nm()
        if self.config.wearer_enabled:
            s.wearer_position_rad[:] = d.qpos[self._q_w]
            s.wearer_velocity_rad_s[:] = d.qvel[self._v_w]
        s.voluntary_torque_nm[:] = self._voluntary
        s.desired_position_rad[:] = self.gait.desired_rad
        s.desired_velocity_rad_s[:] = self.gait.desired_velocity_rad_s
        s.gait_phase_rad = self.gait.phase_rad
        s.gait_frequency_rad_s = self.gait.frequency_rad_s if self.gait.speed_m_s > 0 else 0.0
        s.support_force_n = float(f_z)

"""Joint angles on the wire are the robot's: the simulator's one conversion (DESIGN.md, "Joint angles on
the wire are the robot's, not the SDF's").

The MuJoCo model uses the SDF's joint angles (model convention); Cassie and its UDP packets use
Agility's. Per leg and joint, ``wire = sign * model + offset`` (rad), velocities ``wire = sign * model``
(rad/s), torques ``wire = sign * model`` (N m), with ``sign``/``offset`` from
``generated/robot/cassie_robot.json`` (left hip yaw negated, knee -pi/4, tarsus +1.0123, the rest equal).
:func:`to_wire` and :func:`torque_to_model` / :func:`torque_to_wire` are the only places the simulator
converts; :func:`to_model` is the inverse of :func:`to_wire` (for decoding a packet, tests and tools).

Arrays are the 16 encoder channels: the 10 motors in protocol order (per leg hip roll, hip yaw, hip
pitch, knee, toe; left first), then L shin, tarsus, foot, R shin, tarsus, foot (leg block +150).
"""
from __future__ import annotations

import numpy as np

from . import robot as R

CHANNEL_LEG = np.array([0] * 5 + [1] * 5 + [0] * 3 + [1] * 3)
CHANNEL_JOINT = np.array(R.MOTOR_JOINTS * 2 + R.ENCODER_JOINTS * 2)
SIGN = R.WIRE_SIGN[CHANNEL_LEG, CHANNEL_JOINT]      # (16,)
OFFSET = R.WIRE_OFFSET[CHANNEL_LEG, CHANNEL_JOINT]  # (16,) rad


def to_wire(q, v=None, q_out=None, v_out=None):
    """Model (SDF) positions (and velocities) of the 16 channels -> the robot's convention.
    Writes into ``q_out``/``v_out`` when given (no allocation); returns (q_wire, v_wire or None)."""
    q_out = np.multiply(q, SIGN, out=q_out)
    q_out += OFFSET
    if v is not None:
        v_out = np.multiply(v, SIGN, out=v_out)
    return q_out, v_out


#: torque sign of the 10 motors (protocol order): torques on the wire are in the robot's joint
#: convention too (positive torque drives the wire angle positive), ``tau_wire = sign * tau_model``
TORQUE_SIGN = SIGN[:10].copy()


def torque_to_model(tau_wire, out=None):
    """Commanded torques from the wire (robot convention) -> the model's (SDF) joints (sign ±1)."""
    return np.multiply(tau_wire, TORQUE_SIGN, out)


def torque_to_wire(tau_model, out=None):
    """Model (SDF) joint torques -> the wire's convention (what the drives report)."""
    return np.multiply(tau_model, TORQUE_SIGN, out)


def to_model(q_wire, v_wire=None):
    """The inverse of :func:`to_wire`: (q_model, v_model or None)."""
    q = (np.asarray(q_wire, float) - OFFSET) * SIGN
    return q, (None if v_wire is None else np.asarray(v_wire, float) * SIGN)


def joint_to_model(leg: int, joint: int, wire_angle: float) -> float:
    """One leg joint (``robot.LEG_JOINTS`` index), wire -> model angle (the same conversion, per joint)."""
    return float((wire_angle - R.WIRE_OFFSET[leg, joint]) * R.WIRE_SIGN[leg, joint])

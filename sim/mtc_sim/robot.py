"""Cassie's facts for the simulator, read from ``generated/robot/cassie_robot.json`` (written by ``mtc gen``
from ``codegen/cassie.yaml``, the one list of the robot's facts). Nothing here re-types a number.

Per-motor arrays have 10 entries in protocol order (L hip roll, hip yaw, hip pitch, knee, toe, then R);
joint-side units (N m, rad/s) unless a name says motor. The 16 encoder channels of :mod:`mtc_sim.wire`
are the 10 motors, then L shin, tarsus, foot (toe joint), R shin, tarsus, foot.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np


def json_path() -> str:
    root = os.environ.get("MTC_ROOT") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    return os.path.join(root, "generated", "robot", "cassie_robot.json")


def _load():
    p = json_path()
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise FileNotFoundError("%s: robot facts not readable (run `mtc gen`): %s" % (p, e)) from None


RAW = _load()

GEAR = np.array(RAW["gear"], float)                    # (10,) motor gear ratios
TAU_LIMIT = np.array(RAW["torque_limit"], float)       # (10,) joint-side N m
NO_LOAD_SPEED = np.array(RAW["no_load_speed"], float)  # (10,) joint-side rad/s where the limit reaches 0
MOTOR_ENCODER_BITS = np.array(RAW["motor_encoder_bits"], int)  # (10,) bits per motor revolution
JOINT_ENCODER_BITS = np.array(RAW["joint_encoder_bits"], int)  # (3,) shin, tarsus, toe: bits per joint revolution
TORQUE_DELAY_TICKS = int(RAW["torque_delay_ticks"])
CONTROL_PERIOD_S = float(RAW["control_period_s"])
LEG_JOINTS = list(RAW["leg_joints"])                   # hip_roll, hip_yaw, hip_pitch, knee, shin, tarsus, toe
WIRE_SIGN = np.array(RAW["wire_sign"], float)          # (2, 7): wire = sign * model + offset
WIRE_OFFSET = np.array(RAW["wire_offset"], float)      # (2, 7) rad
STAND_WIRE = np.array(RAW["stand_wire"], float)        # (2, 7) nominal standing pose, wire convention
IMU = dict(RAW["imu"])                                 # position (pelvis frame, m), noise std, saturation
PROTOCOL = RAW["protocol"]

MOTOR_JOINTS = [LEG_JOINTS.index(n) for n in RAW["motor_names"]]          # leg joint index of each motor
ENCODER_JOINTS = [LEG_JOINTS.index(n) for n in RAW["joint_encoder_names"]]  # shin, tarsus, toe

# Resolution (rad, joint side) of the 16 encoder channels: a motor encoder of b bits per motor turn
# resolves 2 pi / (2^b gear) at the joint; a joint encoder 2 pi / 2^b.
RESOLUTION = np.concatenate([2 * math.pi / (2.0 ** MOTOR_ENCODER_BITS * GEAR),
                             np.tile(2 * math.pi / 2.0 ** JOINT_ENCODER_BITS, 2)])

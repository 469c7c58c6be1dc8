"""Names shared by the MuJoCo model, the control model and the simulator.

SDF link/joint -> mtc name. Per leg (prefix `left_` / `right_`):

| mtc joint | SDF joint | role |
|---|---|---|
| hip_roll | *-roll-op | motor 1 (abduction) |
| hip_yaw | *-yaw-op | motor 2 (rotation) |
| hip_pitch | *-pitch-op | motor 3 (flexion) |
| knee | *-knee-op | motor 4 |
| shin | *-knee-shin-joint | knee spring, 1500 N m/rad, encoder |
| tarsus | *-shin-tarsus-joint | ankle, encoder (driven by the knee through the achilles rod) |
| heel_spring | *-tarsus-spring-joint | heel spring, 1250 N m/rad (MuJoCo only: closed by the rod) |
| achilles_rod | *-pitch-rod-joint | ball at the hip-pitch end (MuJoCo only) |
| toe_crank | *-tarsus-crank-joint | foot crank (MuJoCo only: closed by the plantar rod) |
| plantar_rod | *-crank-rod-joint | MuJoCo only |
| toe | *-foot-op | motor 5 (foot), encoder |
"""

SIDES = ("left", "right")

# mtc joint name -> SDF joint name pattern ({s} = left/right)
JOINT_SDF = {
    "hip_roll": "{s}-roll-op",
    "hip_yaw": "{s}-yaw-op",
    "hip_pitch": "{s}-pitch-op",
    "achilles_rod": "{s}-pitch-rod-joint",
    "knee": "{s}-knee-op",
    "shin": "{s}-knee-shin-joint",
    "tarsus": "{s}-shin-tarsus-joint",
    "heel_spring": "{s}-tarsus-spring-joint",
    "toe_crank": "{s}-tarsus-crank-joint",
    "plantar_rod": "{s}-crank-rod-joint",
    "toe": "{s}-foot-op",
}

# mtc body name -> SDF link name pattern
BODY_SDF = {
    "hip_roll": "{s}-hip-roll",
    "hip_yaw": "{s}-hip-yaw",
    "hip_pitch": "{s}-hip-pitch",
    "achilles_rod": "{s}-achilles-rod",
    "knee": "{s}-knee",
    "shin": "{s}-shin",
    "tarsus": "{s}-tarsus",
    "heel_spring": "{s}-heel-spring",
    "toe_crank": "{s}-foot-crank",
    "plantar_rod": "{s}-plantar-rod",
    "foot": "{s}-foot",
}

# body -> (parent body, joint of the body). The MuJoCo kinematic tree of one leg.
LEG_TREE = [
    ("hip_roll", "pelvis", "hip_roll"),
    ("hip_yaw", "hip_roll", "hip_yaw"),
    ("hip_pitch", "hip_yaw", "hip_pitch"),
    ("achilles_rod", "hip_pitch", "achilles_rod"),
    ("knee", "hip_pitch", "knee"),
    ("shin", "knee", "shin"),
    ("tarsus", "shin", "tarsus"),
    ("heel_spring", "tarsus", "heel_spring"),
    ("toe_crank", "tarsus", "toe_crank"),
    ("plantar_rod", "toe_crank", "plantar_rod"),
    ("foot", "tarsus", "toe"),
]

# The five motors of a leg, in the UDP protocol order, with gear ratio, joint-side torque limit (N m)
# and rotor inertia (kg m^2, motor side; MuJoCo armature = rotor inertia * gear^2), from
# codegen/cassie.yaml (the one list of the robot's facts, `mtc_codegen.robot`).
def _motors():
    from .. import robot
    rb = robot.load()
    return [(n, rb.gear[k], rb.torque_limit[k], rb.rotor_inertia[k]) for k, n in enumerate(robot.MOTOR_NAMES)]


MOTORS = _motors()

# The 20 coordinates of the control model.
BASE_COORDS = ["base_x", "base_y", "base_z", "base_roll", "base_pitch", "base_yaw"]
LEG_COORDS = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "shin", "tarsus", "toe"]
COORDS = BASE_COORDS + ["%s_%s" % (s, c) for s in SIDES for c in LEG_COORDS]

# Joint encoders beyond the motors (leg block of the protocol at +150).
JOINT_ENCODERS = ["shin", "tarsus", "toe"]

"""The simulator behaves like the robot (issue 10): the standing robot on the wire in Agility's joint
convention, the stand keyframe, motors (torque-speed envelope, delay), encoders (resolution, FIR and IIR
velocity filters), IMU (noise, saturation), leg-leg collisions, spawn standing and the gantry.

Expected numbers are DESIGN.md's, transcribed here (not read from the code under test): the nominal
standing pose, the wire convention, encoder bits, no-load speeds, IMU noise and saturation."""
import math
import struct

import mujoco
import numpy as np
import pytest
from scipy import signal

from mtc_sim import robot_io as IO
from mtc_sim import scenes, wire
from mtc_sim.sim import Options, Sim
from simutil import MODEL, Server

# DESIGN.md "Joint angles on the wire are the robot's": nominal standing pose (robot convention), per leg
# hip roll, hip yaw, hip pitch, knee, shin, tarsus, foot; right hip roll mirrored.
STAND = {"hip_roll": (0.0045, -0.0045), "hip_yaw": (0.0, 0.0), "hip_pitch": (0.4973, 0.4973),
         "knee": (-1.1997, -1.1997), "shin": (0.0, 0.0), "tarsus": (1.4267, 1.4267), "foot": (-1.5968, -1.5968)}
# wire = sign * SDF + offset: left hip yaw negated, knee -pi/4, tarsus +1.0123 (rad)
CONV = {"hip_roll": ((1, 0), (1, 0)), "hip_yaw": ((-1, 0), (1, 0)), "hip_pitch": ((1, 0), (1, 0)),
        "knee": ((1, -math.pi / 4), (1, -math.pi / 4)), "shin": ((1, 0), (1, 0)),
        "tarsus": ((1, 1.0123), (1, 1.0123)), "foot": ((1, 0), (1, 0))}
MJ_JOINT = {"hip_roll": "hip_roll", "hip_yaw": "hip_yaw", "hip_pitch": "hip_pitch", "knee": "knee", "shin": "shin",
            "tarsus": "tarsus", "foot": "toe"}
GEAR = {"hip_roll": 25, "hip_yaw": 25, "hip_pitch": 16, "knee": 16, "foot": 50}
MOTOR_BITS = {"hip_roll": 13, "hip_yaw": 13, "hip_pitch": 13, "knee": 13, "foot": 18}
JOINT_BITS = {"shin": 18, "tarsus": 18, "foot": 13}
NO_LOAD_RPM = {"hip_roll": 2900, "hip_yaw": 2900, "hip_pitch": 1300, "knee": 1300, "foot": 5500}
TAU_MAX = {"hip_roll": 112.5, "hip_yaw": 112.5, "hip_pitch": 195.2, "knee": 195.2, "foot": 45.0}
MOTORS = ["hip_roll", "hip_yaw", "hip_pitch", "knee", "foot"]
DT = 0.0005


def motor_res(j):
    return 2 * math.pi / (2 ** MOTOR_BITS[j] * GEAR[j])


def joint_res(j):
    return 2 * math.pi / 2 ** JOINT_BITS[j]


def raw_leg(reply, leg):
    """{name: (position, velocity)} of a leg block, read at DESIGN.md's offsets."""
    base = 2 + (332, 510)[leg]
    out = {}
    for i, j in enumerate(MOTORS):
        out[j] = struct.unpack_from("<2f", reply, base + 30 * i + 2)
    for i, j in enumerate(["shin", "tarsus", "foot"]):
        out["j_" + j] = struct.unpack_from("<2f", reply, base + 150 + 8 * i)
    return out


def keyframe():
    m = mujoco.MjModel.from_xml_path(MODEL)
    k = m.key("stand").id
    q = m.key_qpos[k]
    return m, q, {(leg, j): float(q[m.jnt_qposadr[m.joint("%s_%s" % (("left", "right")[leg], MJ_JOINT[j])).id]])
                  for leg in (0, 1) for j in STAND}


def hold(s, kp=400.0, kd=8.0):
    """Motor torques keeping the stand keyframe's motor angles: its ctrl (holding torques) plus PD."""
    k = s.m.key("stand").id
    q0 = s.m.key_qpos[k][s.rob.motor_qadr]
    # in the model's joints, sent as the wire's torques (the robot's joint convention)
    return wire.torque_to_wire(s.m.key_ctrl[k] + kp * (q0 - s.d.qpos[s.rob.motor_qadr]) - kd * s.d.qvel[s.rob.motor_dadr])


# ------------------------------------------------------------------------------ the standing robot
def test_first_packet_is_the_nominal_standing_pose_in_the_robots_convention():
    m, q, key = keyframe()
    with Server("--scene", "flat") as s:
        first = s.send(np.zeros(10))
        s.stop()
    for leg in (0, 1):
        got = raw_leg(first, leg)
        for j in MOTORS:  # the ten motors: DESIGN.md's numbers to one count
            assert got[j][0] == pytest.approx(STAND[j][leg], abs=motor_res(j) + 1e-7), (leg, j)
        # the springs sit at their static deflection (the keyframe's: shin about -0.04 rad, stated in
        # docs/model.md), the tarsus follows them; in the robot's convention to one count
        for j in ("shin", "tarsus", "foot"):
            sg, off = CONV[j][leg]
            assert got["j_" + j][0] == pytest.approx(sg * key[(leg, j)] + off, abs=joint_res(j) + 1e-6), (leg, j)
        deflection = got["j_shin"][0] - STAND["shin"][leg]
        assert -0.06 < deflection < -0.02  # the knee spring carries the robot (about 60 N m)
        assert got["j_tarsus"][0] - STAND["tarsus"][leg] == pytest.approx(-deflection + 0.04, abs=0.03)
        assert got["j_foot"][0] == pytest.approx(STAND["foot"][leg], abs=joint_res("foot"))
        for j in MOTORS:
            assert abs(got[j][1]) < 1e-9  # at rest: the filters start from the first sample


def test_decoding_the_wire_gives_the_keyframe_model_angles():
    m, q, key = keyframe()
    with Server("--scene", "flat") as s:
        first = s.send(np.zeros(10))
        s.stop()
    qw = np.array([raw_leg(first, leg)[j][0] for leg in (0, 1) for j in MOTORS] +
                  [raw_leg(first, leg)["j_" + j][0] for leg in (0, 1) for j in ("shin", "tarsus", "foot")])
    q_model, _ = wire.to_model(qw)
    want = [key[(leg, j)] for leg in (0, 1) for j in MOTORS] + [key[(leg, j)] for leg in (0, 1) for j in ("shin", "tarsus", "foot")]
    res = [motor_res(j) for j in MOTORS] * 2 + [joint_res(j) for j in ("shin", "tarsus", "foot")] * 2
    assert (np.abs(q_model - want) <= np.array(res) + 1e-6).all()


def test_stand_keyframe_is_a_static_equilibrium_standing_on_flat_feet():
    # held at its motor angles (the keyframe's holding torques plus a PD), the robot stays put
    s = Sim(Options(scene="flat", model=MODEL, delay_ms=0, noise=0))
    m, d = s.m, s.d
    z0, q0 = d.qpos[2], d.qpos.copy()
    assert 0.95 < z0 < 1.02  # DESIGN.md: pelvis about 1.0 m (1.01 in the reference simulator, springs unloaded)
    feet = [m.site(n).id for n in ("left_toe", "left_heel", "right_toe", "right_heel")]
    z = d.site_xpos[feet, 2]
    assert np.ptp(z) < 1e-3  # flat: toes and heels at one height ...
    assert abs(z.mean() - 0.0168) < 3e-3  # ... the foot capsules (r 16.8 mm) resting on the ground
    com = d.subtree_com[s.rob.pelvis]
    xs = d.site_xpos[feet, 0]
    assert xs.min() + 0.01 < com[0] < xs.max() - 0.01  # CoM over the support
    for _ in range(1000):  # 0.5 s
        s.step(hold(s))
    assert abs(d.qpos[2] - z0) < 5e-4
    springs = [m.joint(n).qposadr[0] for n in ("left_shin", "right_shin", "left_heel_spring", "right_heel_spring")]
    assert np.abs(d.qpos[springs] - q0[springs]).max() < 2e-3
    assert np.abs(d.qvel[:6]).max() < 0.01
    # the feet carry the robot's weight: 4 floor contacts, normal forces sum to m g
    f = np.zeros(6)
    total = 0.0
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, f)
        total += f[0]
    assert total == pytest.approx(m.body_subtreemass[s.rob.pelvis] * 9.81, rel=0.03)


@pytest.mark.parametrize("name", list(scenes.SCENES))
def test_spawns_standing_on_every_scene(name):
    s = Sim(Options(scene=name, model=MODEL))
    m, d, rob = s.m, s.d, s.rob
    touching = set()
    for i in range(d.ncon):
        g = d.contact.geom[i]
        for a, b in ((g[0], g[1]), (g[1], g[0])):
            if rob.geom_robot[a] and rob.geom_terrain[b]:
                assert rob.geom_foot_side[a] >= 0, "a non-foot geom touches the terrain"
                touching.add(int(rob.geom_foot_side[a]))
    from mtc_sim.model import terrain_height
    gaps = [min(d.site_xpos[m.site(side + e).id, 2] - 0.0168 - terrain_height(m, d, *d.site_xpos[m.site(side + e).id][:2])
                for e in ("_toe", "_heel")) for side in ("left", "right")]
    if name == "sand":  # ripples of +-1 cm under the feet: the higher foot down, the other within 2.5 cm
        assert touching and max(gaps) < 0.025
    else:
        assert touching == {0, 1}, "both feet on the ground"
        assert max(gaps) < 2e-3
    ground = max(s.d.site_xpos[m.site(n).id, 2] for n in ("left_toe", "right_toe")) - 0.0168
    assert 0.9 < d.qpos[2] - ground < 1.02


def test_gantry_holds_a_standing_robot_that_is_not_held_by_its_motors():
    free = Sim(Options(scene="flat", model=MODEL))
    held = Sim(Options(scene="flat", model=MODEL, gantry=True))
    assert held.d.qpos[:7] == pytest.approx(free.d.qpos[:7])  # same spawn: standing on the ground
    start = held.d.qpos[:7].copy()
    for _ in range(600):
        free.step(np.zeros(10))
        held.step(np.zeros(10))
    assert free.d.qpos[2] < start[2] - 0.05  # unpowered, it sags ...
    assert np.abs(held.d.qpos[:3] - start[:3]).max() < 1e-3  # ... on the gantry the pelvis stays
    assert np.dot(held.d.qpos[3:7], start[3:7]) ** 2 > 1 - 1e-6


# ------------------------------------------------------------------------------ motors
@pytest.mark.parametrize("frac", [0.0, 0.3, 0.5, 0.6, 0.75, 0.9, 1.0, 1.2])
def test_motor_limit_at_several_speeds_is_the_formula(frac):
    mm = IO.MotorModel(delay_ticks=0)
    w0 = np.array([NO_LOAD_RPM[j] * 2 * math.pi / 60 / GEAR[j] for j in MOTORS] * 2)  # joint side
    tmax = np.array([TAU_MAX[j] for j in MOTORS] * 2)
    w = frac * w0 * np.array([1, -1] * 5)
    for sgn in (1, -1):
        got = mm.apply(sgn * np.full(10, 1000.0), w, False).copy()
        want = np.clip(2 * tmax * (1 - np.abs(w) / w0), 0, tmax)  # DESIGN.md: limit of |w_motor| / w_max
        assert got == pytest.approx(sgn * want, abs=1e-9)
    small = np.full(10, 1.0)
    assert mm.apply(small, w, False) == pytest.approx(np.minimum(small, np.clip(2 * tmax * (1 - np.abs(w) / w0), 0, tmax)))


def test_delay_is_exactly_six_ticks_by_default():
    s = Sim(Options(scene="flat", model=MODEL))  # the defaults must be the robot's
    pulse = np.zeros(10)
    pulse[3] = 7.0
    applied = []
    for k in range(20):
        s.step(pulse if k == 5 else np.zeros(10))
        applied.append(s.applied[3])
    assert [k for k, a in enumerate(applied) if a != 0] == [11]
    assert applied[11] == 7.0
    assert s.out.drives[0, 3, 2] == 0.0  # the drive reported it at tick 11, zero again now


# ------------------------------------------------------------------------------ encoders
def _feed(enc, qs):
    ps, vs = [], []
    for q in qs:
        p, v = enc.read(q)
        ps.append(p.copy())
        vs.append(v.copy())
    return np.array(ps), np.array(vs)


def test_quantization_steps_are_the_encoder_resolutions():
    enc = IO.Encoders(DT)
    n = 4001
    res = [motor_res(j) for j in MOTORS] * 2 + [joint_res(j) for j in ("shin", "tarsus", "foot")] * 2
    ramp = np.linspace(0.0, 1.0, n)[:, None] * (40 * np.array(res)) + 0.3  # 40 counts in 4000 small steps (model)
    p, _ = _feed(enc, ramp)
    for c in range(16):
        steps = np.unique(np.round(np.abs(np.diff(p[:, c])), 15))
        steps = steps[steps > 0]
        assert steps == pytest.approx(np.full(steps.size, res[c]), rel=1e-6), c
        # and the levels are integer multiples of the resolution in the robot's convention
        k = p[:, c] / res[c]
        assert np.abs(k - np.round(k)).max() < 1e-6, c
    # the wire convention: left hip yaw runs the other way, the knee is offset by -pi/4
    assert np.sign(p[-1, 1] - p[0, 1]) == -1 and np.sign(p[-1, 6] - p[0, 6]) == 1
    assert p[0, 3] == pytest.approx(0.3 - math.pi / 4, abs=motor_res("knee"))


def test_drive_velocity_fir_is_the_least_squares_slope_of_nine_samples():
    enc = IO.Encoders(DT)
    res = np.array([motor_res(j) for j in MOTORS] * 2 + [joint_res(j) for j in ("shin", "tarsus", "foot")] * 2)
    # a ramp of exactly 3 counts per tick (no quantization error): exact velocity after 9 samples
    n = 40
    q = np.outer(np.arange(n), 3 * res) * wire.SIGN + 0.0  # model positions whose wire positions are exact
    q = (np.outer(np.arange(n), 3 * res) + 1e-3 * res) * wire.SIGN  # a hair off the thresholds
    _, v = _feed(enc, q)
    assert v[10:, :10] == pytest.approx(np.tile(3 * res[:10] / DT, (n - 10, 1)), rel=1e-9)
    # impulse response to a one-count step: h_i = (4 - i) / (60 dt), i = 0..8, then nothing
    enc = IO.Encoders(DT)
    step = np.zeros((20, 16))
    step[5:, :10] = res[:10] * 1.0004 * wire.SIGN[:10]
    _, v = _feed(enc, step)
    v_counts = v[:, 0] / res[0] * wire.SIGN[0]
    h = np.array([(4 - i) / (60 * DT) for i in range(9)])
    assert v_counts[:5] == pytest.approx(0, abs=1e-9)
    assert v_counts[5:14] == pytest.approx(np.cumsum(h), rel=1e-9, abs=1e-6)  # a step: the running sum of h
    assert v_counts[14:] == pytest.approx(0, abs=1e-6)
    # group delay 4 ticks: a 10 Hz sine's velocity estimate equals its derivative 2 ms earlier
    enc = IO.Encoders(DT)
    t = np.arange(2000) * DT
    A = 0.2
    q = np.outer(A * np.sin(2 * np.pi * 10 * t), np.ones(16))
    _, v = _feed(enc, q)
    want = A * 2 * np.pi * 10 * np.cos(2 * np.pi * 10 * (t - 4 * DT))
    assert v[100:, 2] == pytest.approx(want[100:] * wire.SIGN[2], abs=0.02 * A * 2 * np.pi * 10)


def test_joint_velocity_iir_is_the_documented_butterworth():
    # the documented design: 2nd-order Butterworth at 100 Hz (bilinear, prewarped, 2 kHz) of the backward
    # difference of the quantized position. Reference: scipy.signal on the same quantized positions.
    enc = IO.Encoders(DT)
    rng = np.random.default_rng(1)
    n = 3000
    q = np.zeros((n, 16))
    q[:, 10:] = np.cumsum(rng.normal(0, 2e-3, (n, 6)), axis=0)  # random walks
    p, v = _feed(enc, q)
    b, a = signal.butter(2, 100.0, fs=1 / DT)
    x = np.diff(p[:, 10:], axis=0, prepend=p[:1, 10:]) / DT
    assert v[:, 10:] == pytest.approx(signal.lfilter(b, a, x, axis=0), abs=1e-6)
    # frequency response: |H|^2 = 1 / (1 + (tan(w dt / 2) / tan(pi fc dt))^4), times the difference's
    # 2 sin(w dt / 2) / dt; -3 dB at 100 Hz
    for f in (5.0, 50.0, 100.0, 200.0, 400.0):
        enc = IO.Encoders(DT)
        t = np.arange(4000) * DT
        A = 0.5
        q = np.zeros((t.size, 16))
        q[:, 10] = A * np.sin(2 * np.pi * f * t)
        _, v = _feed(enc, q)
        y = v[2000:, 10]
        tt = t[2000:]
        C = np.column_stack([np.sin(2 * np.pi * f * tt), np.cos(2 * np.pi * f * tt)])
        amp = np.hypot(*np.linalg.lstsq(C, y, rcond=None)[0])
        w = 2 * np.pi * f
        H = 1 / math.sqrt(1 + (math.tan(w * DT / 2) / math.tan(math.pi * 100 * DT)) ** 4)
        assert amp == pytest.approx(A * 2 * math.sin(w * DT / 2) / DT * H, rel=0.01), f
    # step response of the velocity (a ramp from rest): unit DC gain, the Butterworth's ~4 % overshoot
    enc = IO.Encoders(DT)
    q = np.zeros((400, 16))
    q[50:, 10] = np.arange(350) * 0.4 * DT  # 0.4 rad/s from tick 50
    _, v = _feed(enc, q)
    y = v[:, 10] / 0.4
    assert y[-50:] == pytest.approx(1.0, abs=0.1)  # (quantization: 0.2 rad/s per count/tick)
    assert 1.0 < y[50:150].max() < 1.25


# ------------------------------------------------------------------------------ IMU
def test_imu_noise_statistics_and_saturation():
    s = Sim(Options(scene="flat", model=MODEL, gantry=True, clearance=0.1, seed=4))  # default noise: the robot's
    clean = Sim(Options(scene="flat", model=MODEL, gantry=True, clearance=0.1, noise=0))
    g, a = [], []
    for _ in range(3000):
        s.step(np.zeros(10))
        clean.step(np.zeros(10))
        g.append(s.out.gyro - clean.out.gyro)
        a.append(s.out.accel - clean.out.accel)
    g, a = np.array(g[500:]), np.array(a[500:])
    assert np.std(g, axis=0) == pytest.approx([5e-4] * 3, rel=0.08)  # DESIGN.md: 5e-4 rad/s
    assert np.std(a, axis=0) == pytest.approx([1e-2] * 3, rel=0.08)  # 1e-2 m/s^2
    assert np.abs(g.mean(axis=0)).max() < 5e-5 and np.abs(a.mean(axis=0)).max() < 1e-3
    assert np.abs(np.corrcoef(g[:-1, 0], g[1:, 0])[0, 1]) < 0.1  # white
    imu = IO.Imu(0.0, 0.0, np.random.default_rng(0))
    raw = np.array([50.0, -40.0, 1.0, 200.0, -160.0, 9.81, 1, 0, 0, 0])
    out = imu.read(raw.copy())
    assert out[:6] == pytest.approx([34.9, -34.9, 1.0, 157.0, -157.0, 9.81])
    assert out[6:] == pytest.approx([1, 0, 0, 0])


# ------------------------------------------------------------------------------ legs collide
def _cross(log=None, collide=True):
    """On the gantry, both hips roll inwards (left hip roll negative, right positive: adduction) for 0.3 s.
    Returns (sim, smallest left-minus-right foot y (m), robot-robot geom pairs seen)."""
    s = Sim(Options(scene="flat", model=MODEL, gantry=True, clearance=0.2, delay_ms=0, noise=0), log)
    if not collide:  # the same robot without the leg-leg contacts (control)
        legs = np.array(["shin" in n or "tarsus" in n or "foot" in n for n in (s.m.geom(g).name for g in range(s.m.ngeom))])
        s.m.geom_contype[legs & s.rob.geom_robot] = 1
        s.m.geom_conaffinity[legs & s.rob.geom_robot] = 0
    cmd = np.zeros(10)
    cmd[0], cmd[5] = -80.0, 80.0
    feet = [s.m.body(n).id for n in ("left_foot", "right_foot")]
    gap, pairs = [], set()
    for _ in range(600):
        s.step(cmd)
        gap.append(s.d.xpos[feet[0], 1] - s.d.xpos[feet[1], 1])
        for i in range(s.d.ncon):
            g = s.d.contact.geom[i]
            if s.rob.geom_robot[g[0]] and s.rob.geom_robot[g[1]]:
                pairs.add(tuple(sorted(s.m.geom(x).name for x in g)))
    s.close()
    return s, min(gap), pairs


def test_legs_collide_when_crossed(tmp_path):
    # the legs meet in the middle and stop there instead of passing through each other
    log = str(tmp_path / "x.npz")
    _, gap, pairs = _cross(log)
    assert pairs and all(a.startswith("left_") and b.startswith("right_") for a, b in pairs)  # only across the legs
    assert ("left_foot_collision", "right_foot_collision") in pairs
    assert gap > 0.02  # the feet stay apart (capsules of r 16.8 mm)
    assert np.load(log)["leg_contact"].any()
    _, gap_free, pairs_free = _cross(collide=False)
    assert not pairs_free and gap_free < -0.05  # without the contacts the feet pass through each other


def test_leg_geoms_do_not_collide_within_a_leg():
    m = mujoco.MjModel.from_xml_path(MODEL)
    by_leg = {"left": [], "right": []}
    for g in range(m.ngeom):
        n = m.geom(g).name
        for side in by_leg:
            if n.startswith(side) and n.endswith("collision") and any(b in n for b in ("shin", "tarsus", "foot")):
                by_leg[side].append(g)
    assert len(by_leg["left"]) == len(by_leg["right"]) == 3
    can = lambda a, b: bool((m.geom_contype[a] & m.geom_conaffinity[b]) | (m.geom_contype[b] & m.geom_conaffinity[a]))
    for a in by_leg["left"]:
        for b in by_leg["right"]:
            assert can(a, b)
        for b in by_leg["left"]:
            assert not can(a, b)
    pelvis = m.geom("pelvis_collision").id
    assert not any(can(pelvis, g) for g in by_leg["left"] + by_leg["right"])


def test_a_positive_wire_torque_drives_the_wire_angle_positive():
    """Torques on the wire carry the robot's joint convention, like the angles: for every motor, a
    positive torque on the wire (the robot on the gantry, legs free) moves that motor's wire angle
    further up than the same negative torque does, including the left hip yaw whose SDF axis is the
    opposite one. The drives report the command in the wire's sign."""
    def end_angle(k, tau):
        s = Sim(Options(scene="flat", model=MODEL, delay_ms=0, noise=0, gantry=True))
        cmd = np.zeros(10)
        cmd[k] = tau
        for _ in range(100):  # 50 ms
            s.step(cmd.copy())
        assert s.out.drives[k // 5, k % 5, 2] == pytest.approx(tau, rel=1e-6)
        return wire.to_wire(s.d.qpos[s._q16])[0][k]
    for k in range(10):
        tau = 8.0 if k % 5 != 4 else 1.0
        assert end_angle(k, tau) - end_angle(k, -tau) > 2e-3, k

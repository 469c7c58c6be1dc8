"""The paper's terrains as reproducible MuJoCo scenes (built with ``mujoco.MjSpec`` from a seed).

World frame: x forward (the walking direction), z up, metres. The robot spawns at ``Spawn`` (x, y and the
terrain height there), facing +x. Every terrain geom is named ``terrain_*`` and sits in geom group
``TERRAIN_GROUP``; loose bodies (pebbles) are named ``loose_*`` and count as terrain for contacts.
A scene uses the random generator it is given and nothing else, so the same seed gives the same scene.

Contact parameters (MuJoCo ``solref = [timeconst, dampratio]``, ``solimp = [dmin, dmax, width]``):
hard ground uses the robot model's collision values (solref 0.005 s, condim 4: torsional friction
for the line feet); compliant ground (sand, gravel bed) uses a longer time constant and a
lower ``dmin`` so the foot sinks a few centimetres.
Moving belts are static geoms with a tangential ``surfacevel`` (local frame), MuJoCo's conveyor model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

TERRAIN_GROUP = 5

HARD = dict(friction=[1.0, 0.005, 0.0001], solref=[0.005, 1.0], condim=4)  # the robot model's own contact
SAND = dict(condim=4, friction=[0.6, 0.005, 0.0001], solref=[0.04, 1.2], solimp=[0.3, 0.95, 0.03, 0.5, 2.0])
GRAVEL_BED = dict(condim=4, friction=[0.8, 0.005, 0.0001], solref=[0.02, 1.0], solimp=[0.6, 0.95, 0.01, 0.5, 2.0])
WET_GRASS = dict(condim=4, friction=[0.35, 0.005, 0.0001], solref=[0.01, 1.0], solimp=[0.8, 0.95, 0.005, 0.5, 2.0])


@dataclass
class Spawn:
    """Where the robot starts: ground point under the pelvis (m) and heading (rad, about z)."""
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0


@dataclass
class Scene:
    name: str
    summary: str
    params: dict
    build: object  # (spec, rng, params) -> Spawn
    tags: list = field(default_factory=list)


def _geom(parent, name, gtype, size, pos, quat=None, **contact):
    g = parent.add_geom()
    g.name = name
    g.type = gtype
    g.size = list(size) + [0.0] * (3 - len(size))
    g.pos = list(pos)
    if quat is not None:
        g.quat = list(quat)
    g.group = TERRAIN_GROUP
    g.contype, g.conaffinity = 1, 1
    g.rgba = contact.pop("rgba", [0.55, 0.55, 0.5, 1.0])
    for k, v in {**HARD, **contact}.items():
        setattr(g, k, v)
    return g


def _quat_y(deg):
    """Rotation about world y by -deg: the local +x axis rises at deg (uphill towards +x)."""
    a = math.radians(-deg) / 2
    return [math.cos(a), 0.0, math.sin(a), 0.0]


def _plane(spec, z=0.0, **contact):
    return _geom(spec.worldbody, "terrain_floor", mujoco.mjtGeom.mjGEOM_PLANE, [50, 50, 0.1], [0, 0, z], **contact)


def _box(spec, name, x0, x1, z_top, y_half=2.0, depth=0.5, **contact):
    """A static box spanning x in [x0, x1] with its top face at z_top."""
    return _geom(spec.worldbody, name, mujoco.mjtGeom.mjGEOM_BOX, [(x1 - x0) / 2, y_half, depth / 2],
                 [(x0 + x1) / 2, 0.0, z_top - depth / 2], **contact)


def _slope(spec, name, x_start, deg, length, y_half=2.0, thick=0.3, **contact):
    """A tilted slab whose top face starts at (x_start, 0) and rises at deg over length (m, along the slope)."""
    th = math.radians(deg)
    cx = x_start + (length / 2) * math.cos(th) + (thick / 2) * math.sin(th)
    cz = (length / 2) * math.sin(th) - (thick / 2) * math.cos(th)
    return _geom(spec.worldbody, name, mujoco.mjtGeom.mjGEOM_BOX, [length / 2, y_half, thick / 2],
                 [cx, 0.0, cz], _quat_y(deg), **contact)


def _smooth_noise(rng, nrow, ncol, cells):
    """Smooth random field in [-1, 1]: coarse uniform grid (cells apart) bilinearly upsampled."""
    gr, gc = nrow // cells + 2, ncol // cells + 2
    coarse = rng.uniform(-1.0, 1.0, size=(gr, gc))
    r = np.arange(nrow) / cells
    c = np.arange(ncol) / cells
    r0, c0 = np.floor(r).astype(int), np.floor(c).astype(int)
    fr, fc = (r - r0)[:, None], (c - c0)[None, :]
    a = coarse[r0][:, c0]
    b = coarse[r0][:, c0 + 1]
    cc = coarse[r0 + 1][:, c0]
    d = coarse[r0 + 1][:, c0 + 1]
    return (1 - fr) * ((1 - fc) * a + fc * b) + fr * ((1 - fc) * cc + fc * d)


def _hfield(spec, name, heights, x0, x1, y_half, base=0.1, **contact):
    """Heightfield over x in [x0, x1], y in [-y_half, y_half]; heights (nrow=y, ncol=x) in metres above z=0."""
    heights = np.asarray(heights, dtype=float)
    lo, hi = float(heights.min()), float(heights.max())
    top = max(hi - lo, 1e-4)
    h = spec.add_hfield()
    h.name = name
    h.nrow, h.ncol = heights.shape
    h.size = [(x1 - x0) / 2, y_half, top, base]
    h.userdata = list(((heights - lo) / top).ravel())
    g = _geom(spec.worldbody, "terrain_" + name, mujoco.mjtGeom.mjGEOM_HFIELD, [1, 1, 1],
              [(x0 + x1) / 2, 0.0, lo], **contact)
    g.hfieldname = name
    return g


# ---------------------------------------------------------------- scene builders

def _flat(spec, rng, p):
    _plane(spec)
    return Spawn()


def _incline(spec, rng, p):
    _plane(spec)
    _slope(spec, "terrain_incline", p["start_x"], p["deg"], p["length"])
    return Spawn()


def _wet_slope(spec, rng, p):
    _plane(spec, **WET_GRASS)
    n_x = int(p["length_x"] / p["cell"])
    n_y = int(2 * p["half_width"] / p["cell"])
    x = np.arange(n_x) * p["cell"]
    bumps = p["bump"] * _smooth_noise(rng, n_y, n_x, p["bump_cells"])
    taper = np.clip(x / 0.3, 0.0, 1.0)[None, :]  # flush with the pad at the foot of the slope
    heights = math.tan(math.radians(p["deg"])) * x[None, :] + bumps * taper
    _hfield(spec, "wet_slope", heights, p["start_x"], p["start_x"] + p["length_x"], p["half_width"], **WET_GRASS)
    return Spawn()


def _stairs(spec, rng, p):
    _plane(spec)
    x = p["start_x"]
    for i in range(p["steps"]):
        z = (i + 1) * p["rise"]
        last = i == p["steps"] - 1
        _box(spec, "terrain_step%d" % i, x, x + (p["landing"] if last else p["run"]), z, depth=z)
        x += p["run"]
    return Spawn()


def _pebbles(spec, rng, x0, x1, y_half, r_min, r_max, spacing, density, prefix="loose"):
    """Loose free spheres on a jittered grid (no overlaps: spacing > 2 r_max), resting on z=0.
    They start asleep (MuJoCo island sleeping) and wake when touched, so a resting layer costs little."""
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
    n = 0
    for xi in np.arange(x0, x1, spacing):
        for yi in np.arange(-y_half, y_half, spacing):
            r = rng.uniform(r_min, r_max)
            j = (spacing / 2 - r) * 0.9
            b = spec.worldbody.add_body()
            b.name = "%s_%d" % (prefix, n)
            b.pos = [xi + rng.uniform(-j, j), yi + rng.uniform(-j, j), r]
            b.add_freejoint()
            b.sleep = mujoco.mjtSleepPolicy.mjSLEEP_INIT
            g = b.add_geom()
            g.name = "%s_geom_%d" % (prefix, n)
            g.type = mujoco.mjtGeom.mjGEOM_SPHERE
            g.size = [r, 0, 0]
            g.density = density
            g.group = TERRAIN_GROUP
            g.contype, g.conaffinity = 1, 1
            g.condim = 3
            g.friction = [0.8, 0.01, 0.001]
            g.rgba = [0.5, 0.45, 0.4, 1]
            n += 1
    return n


def _stones(spec, rng, x0, x1, y_half, count, h_min, h_max, prefix="terrain_stone"):
    """Static half-buried ellipsoids (random size and heading): small rocks."""
    for i in range(count):
        h = rng.uniform(h_min, h_max)
        a, b = rng.uniform(1.0, 2.0) * h, rng.uniform(1.0, 2.0) * h
        yaw = rng.uniform(0, math.pi)
        _geom(spec.worldbody, "%s%d" % (prefix, i), mujoco.mjtGeom.mjGEOM_ELLIPSOID, [a, b, 2 * h],
              [rng.uniform(x0, x1), rng.uniform(-y_half, y_half), -h],
              [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)], rgba=[0.4, 0.4, 0.42, 1])


def _sand(spec, rng, p):
    n = int(p["extent"] / p["cell"])
    heights = p["ripple"] * _smooth_noise(rng, n, n, p["ripple_cells"])
    _hfield(spec, "sand", heights, -p["extent"] / 2, p["extent"] / 2, p["extent"] / 2, **SAND)
    return Spawn(z=float(heights[n // 2, n // 2]) + 0.0)


def _gravel(spec, rng, p):
    _plane(spec, **GRAVEL_BED)
    _pebbles(spec, rng, p["x0"], p["x1"], p["half_width"], p["r_min"], p["r_max"], p["spacing"], p["density"])
    return Spawn(z=2 * p["r_max"])  # on top of the loose layer


def _rocks(spec, rng, p):
    _plane(spec)
    _stones(spec, rng, p["x0"], p["x1"], p["half_width"], p["count"], p["h_min"], p["h_max"])
    return Spawn()


def _playground(spec, rng, p):
    s0, s1, s2, s3 = p["sand_x"], p["gravel_x"], p["rocks_x"], p["end_x"]
    _box(spec, "terrain_pad", -3.0, s0, 0.0)
    _box(spec, "terrain_sand", s0, s1, 0.0, **SAND, rgba=[0.85, 0.75, 0.5, 1])
    _box(spec, "terrain_gravel_bed", s1, s2, 0.0, **GRAVEL_BED)
    _pebbles(spec, rng, s1, s2, p["half_width"], 0.01, 0.02, 0.06, 2600.0)
    _box(spec, "terrain_rocks_bed", s2, s3, 0.0)
    _stones(spec, rng, s2, s3, p["half_width"], p["stones"], 0.01, 0.04)
    _box(spec, "terrain_end", s3, s3 + 5.0, 0.0)
    return Spawn()


def _walkway(spec, rng, p):
    _plane(spec, z=-0.05)
    if p["x0"] > -3.0:  # the landing before the belt: still, level with it (the robot walks onto the belt)
        _box(spec, "terrain_landing", -3.0, p["x0"], 0.0, y_half=p["half_width"])
    g = _box(spec, "terrain_belt", p["x0"], p["x1"], 0.0, y_half=p["half_width"], rgba=[0.2, 0.2, 0.25, 1])
    g.surfacevel = [p["speed"], 0.0, 0.0, 0.0, 0.0, 0.0]
    return Spawn()


def _treadmill(spec, rng, p):
    _plane(spec, z=-1.0)
    th = math.radians(p["deg"])
    g = _slope(spec, "terrain_belt", -p["length"] / 2 * math.cos(th), p["deg"], p["length"],
               y_half=p["half_width"], rgba=[0.2, 0.2, 0.25, 1])
    g.surfacevel = [-p["speed"], 0.0, 0.0, 0.0, 0.0, 0.0]  # belt surface runs downhill (local -x), like a treadmill
    return Spawn(z=p["length"] / 2 * math.sin(th))


SCENES: dict[str, Scene] = {}


def _add(name, summary, build, **params):
    SCENES[name] = Scene(name, summary, params, build)


_add("flat", "level hard ground (plane, friction 1.0)", _flat)
for _d in (4, 8, 15, 20):
    _add("incline-%d" % _d, "flat pad, then a %d deg uphill slab from x = start_x (hard, friction 1.0)" % _d,
         _incline, deg=float(_d), start_x=1.0, length=20.0)
_add("wet-slope-22", "flat pad, then a 22 deg slope, low friction (wet grass), smooth random bumps",
     _wet_slope, deg=22.0, start_x=1.0, length_x=8.0, half_width=1.5, cell=0.05, bump=0.03, bump_cells=6)
_add("stairs-hw", "the paper's hardware stairs: 5 steps, rise 0.0635 m (2.5 in) x run 0.305 m (12 in)",
     _stairs, steps=5, rise=0.0635, run=0.305, start_x=1.0, landing=3.0)
_add("stairs-20x25", "5 steps, rise 0.20 m x run 0.25 m (the trajectories' stairs)",
     _stairs, steps=5, rise=0.20, run=0.25, start_x=1.0, landing=3.0)
_add("sand", "compliant sand: soft contact (solref 0.04 s), friction 0.6, ripples of 1 cm",
     _sand, extent=12.0, cell=0.1, ripple=0.01, ripple_cells=5)
_add("gravel", "firm soft bed plus a loose layer of free pebbles (spheres r 1-2 cm, 2600 kg/m^3)",
     _gravel, x0=-0.4, x1=2.6, half_width=0.3, r_min=0.01, r_max=0.02, spacing=0.06, density=2600.0)
_add("rocks", "hard ground strewn with small static stones (1-4 cm high, random heading)",
     _rocks, x0=0.5, x1=5.0, half_width=0.6, count=90, h_min=0.01, h_max=0.04)
_add("playground", "the Robot Playground: pad, sand, then gravel (loose pebbles), then rocks",
     _playground, sand_x=0.8, gravel_x=3.0, rocks_x=5.0, end_x=7.0, half_width=0.4, stones=50)
_add("walkway", "a moving walkway: a still landing, then from x0 a belt whose surface moves at speed (m/s, +x); "
     "x0=-3 puts the robot on the belt from the start",
     _walkway, speed=0.5, x0=1.5, x1=30.0, half_width=0.8)
_add("treadmill-incline", "an inclined treadmill: belt at deg uphill, surface running downhill at speed",
     _treadmill, deg=8.0, speed=0.5, length=6.0, half_width=0.6)


def build_terrain(spec: mujoco.MjSpec, name: str, seed: int = 0, overrides: dict | None = None) -> Spawn:
    """Adds scene ``name``'s terrain to ``spec`` (deterministic for a seed); returns the spawn point."""
    if name not in SCENES:
        raise KeyError(name)
    sc = SCENES[name]
    params = dict(sc.params)
    for k, v in (overrides or {}).items():
        if k not in params:
            raise KeyError("%s: no parameter %r (has %s)" % (name, k, ", ".join(sorted(params))))
        params[k] = type(params[k])(v)
    rng = np.random.default_rng(seed)
    return sc.build(spec, rng, params)

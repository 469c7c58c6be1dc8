"""The feet: the SDF's right foot and right plantar rod are turned 1.15 deg against the mirror image of the
left ones (docs/model.md, "The right foot"); the generator mirrors them. Needs the installed
example-robot-data SDF (scripts/setup installs it)."""
import math
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mtc_codegen.model import mirror, paths, sdf

ROOT = Path(__file__).resolve().parents[2]
XML = ROOT / "generated" / "model" / "cassie.xml"


def _sdf_path():
    p = paths.sdf_path()
    if not Path(p).is_file():
        pytest.skip("needs example-robot-data's cassie_v2.sdf (scripts/setup installs it)")
    return p


def test_the_sdf_text_says_so():
    # read the link poses from the file's text, independently of the parser
    text = Path(_sdf_path()).read_text()
    pose = {}
    for name, body in re.findall(r"<link name='([\w-]+)'>\s*<pose>([^<]+)</pose>", text):
        pose[name] = [float(x) for x in body.split()]
    for link in ("plantar-rod", "foot", "tarsus", "foot-crank"):
        left, right = pose["left-" + link], pose["right-" + link]
        assert right[0] == left[0] and right[1] == -left[1] and right[2] == left[2]  # positions mirrored
    assert pose["left-foot"][4] == pose["left-plantar-rod"][4] == pose["right-tarsus"][4] == 1.3439
    assert pose["right-foot"][4] == pose["right-plantar-rod"][4] == 1.364  # the odd ones
    assert math.degrees(1.364 - 1.3439) == pytest.approx(1.15, abs=0.005)


def test_mirror_check_finds_exactly_those_two_links_and_corrects_them():
    raw = sdf.parse(_sdf_path())
    off = {n: ang for n, dp, ang, _ in mirror.check(raw) if ang > mirror.TOLERANCE_DEG}
    assert set(off) == {"foot", "plantar-rod"}
    assert off["foot"] == pytest.approx(1.1516, abs=1e-3)
    assert all(dp < 1e-9 for _, dp, _, _ in mirror.check(raw))  # every position is mirrored already
    fixed = sdf.load(_sdf_path())
    assert sorted(n for n, _ in fixed.mirror_fixes) == ["right-foot", "right-plantar-rod"]
    assert max(ang for _, _, ang, _ in mirror.check(fixed)) < 0.1  # what is left: the SDF's rpy rounding
    assert np.array_equal(fixed.links["right-foot"].X_M.p, raw.links["right-foot"].X_M.p)


def test_generated_model_is_mirror_symmetric_at_the_feet():
    m = mujoco.MjModel.from_xml_path(str(XML))
    text = XML.read_text()
    anchors = {s: [float(x) for x in re.search(r'<connect name="%s_plantar_rod_closure"[^>]*anchor="([^"]+)"' % s, text).group(1).split()]
               for s in ("left", "right")}
    assert anchors["left"] == pytest.approx([0.35, -0.0060, -0.0068], abs=1e-4)
    # mirrored to 0.1 um (the SDF's 1.5708 for pi/2 leaves the right crank 4e-6 rad off the mirror image)
    assert anchors["right"] == pytest.approx([anchors["left"][0], anchors["left"][1], -anchors["left"][2]], abs=1e-6)
    assert abs(anchors["right"][1] - anchors["left"][1]) < 1e-6  # the SDF's right anchor had y = -0.00007
    for b in ("foot", "plantar_rod"):
        ql, qr = m.body_quat[m.body("left_" + b).id], m.body_quat[m.body("right_" + b).id]
        assert abs(abs(float(np.dot(ql, qr))) - 1) < 1e-9, b  # same orientation in the parent (as the SDF's tarsus)
    # at the keyframe both toes have the same angle and both feet are flat
    k = m.key("stand").id
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, k)
    mujoco.mj_forward(m, d)
    assert d.qpos[m.joint("left_toe").qposadr[0]] == d.qpos[m.joint("right_toe").qposadr[0]]
    for s in ("left", "right"):
        assert abs(d.site_xpos[m.site(s + "_toe").id, 2] - d.site_xpos[m.site(s + "_heel").id, 2]) < 1e-3

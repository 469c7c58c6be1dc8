"""codegen/cassie.yaml, the one list of Cassie's facts, and the copies generated from it."""
import copy
import json
import math
from pathlib import Path

import pytest
import yaml

from mtc_codegen import robot as R

ROOT = Path(__file__).resolve().parents[2]


def test_spec_matches_design_md_facts():
    rb = R.load()
    # DESIGN.md "Motors and sensors": joint-side full torque to 6.1, 4.25, 5.8 rad/s, zero at 12.1, 8.5, 11.5
    for k, (half, zero) in zip((0, 2, 4), ((6.1, 12.1), (4.25, 8.5), (5.8, 11.5))):
        assert abs(rb.no_load_speed[k] - zero) < 0.06, k
        assert rb.speed_limit(k, half - 0.05) == rb.torque_limit[k]
        assert rb.speed_limit(k, zero + 0.05) == 0.0
        assert 0.0 < rb.speed_limit(k, 0.75 * zero) < rb.torque_limit[k]
    assert rb.gear == [25.0, 25.0, 16.0, 16.0, 50.0] * 2
    assert rb.torque_limit == [112.5, 112.5, 195.2, 195.2, 45.0] * 2


def test_wire_conversion_of_the_standing_pose_closes_the_four_bar():
    """DESIGN.md: tarsus = 13 deg - knee (robot), tarsus = -(knee + shin) (SDF)."""
    rb = R.load()
    knee, shin, tarsus = 3, 4, 5
    for leg in range(2):
        k = rb.stand_model(leg, knee)
        s = rb.stand_model(leg, shin)
        t = rb.stand_model(leg, tarsus)
        assert abs(t + (k + s)) < 2e-4
        assert abs(rb.stand_wire[leg][tarsus] - (math.radians(13) - rb.stand_wire[leg][knee])) < 2e-3
        for j in range(7):
            x = 0.3 * (j + 1)
            assert rb.to_model(leg, j, rb.to_wire(leg, j, x)) == pytest.approx(x, abs=1e-15)
    # left hip yaw negated, knee -pi/4, tarsus +1.0123
    assert rb.to_wire(0, 1, 0.2) == -0.2 and rb.to_wire(1, 1, 0.2) == 0.2
    assert rb.to_wire(0, knee, 0.0) == pytest.approx(-math.pi / 4)
    assert rb.to_wire(1, tarsus, 0.0) == pytest.approx(1.0123)


def test_protocol_layout_matches_design_offsets():
    lay = R.load().protocol["layout"]
    off = {n: o for n, o, *_ in lay["cassie_out_t"]}
    assert off["radio"] == 193 and off["vector_nav"] == 259 and off["left_leg"] == 332
    assert off["right_leg"] == 510 and off["is_calibrated"] == 688 and off["messages"] == 689
    vn = {n: o for n, o, *_ in lay["vector_nav"]}
    assert 259 + vn["angular_velocity"] == 282 and 259 + vn["orientation"] == 306
    leg = {n: o for n, o, *_ in lay["leg"]}
    assert leg["shin_position"] == 150 and leg["reed_switch_state"] == 177


def _write(tmp_path, raw):
    p = tmp_path / "cassie.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


def test_a_gap_in_a_struct_is_refused_naming_the_field(tmp_path):
    raw = yaml.safe_load(R.SPEC.read_text())
    bad = copy.deepcopy(raw)
    bad["protocol"]["structs"]["drive"]["fields"][2][1] = 7
    with pytest.raises(R.SpecError, match=r"protocol\.structs\.drive\.fields\[2\].*expected 6"):
        R.load(_write(tmp_path, bad))
    bad = copy.deepcopy(raw)
    bad["protocol"]["structs"]["cassie_out_t"]["size"] = 698
    with pytest.raises(R.SpecError, match=r"cassie_out_t: fields cover 697 bytes, size is 698"):
        R.load(_write(tmp_path, bad))


def test_bad_joint_entries_are_refused(tmp_path):
    raw = yaml.safe_load(R.SPEC.read_text())
    bad = copy.deepcopy(raw)
    bad["joints"][3]["sign"] = [1, 2]
    with pytest.raises(R.SpecError, match=r"joints\.knee\.sign: expected 1 or -1"):
        R.load(_write(tmp_path, bad))
    bad = copy.deepcopy(raw)
    bad["joints"][0]["range"] = [[0.3, -0.2], [-0.3, 0.2]]
    with pytest.raises(R.SpecError, match=r"joints\.hip_roll\.range: expected lo < hi"):
        R.load(_write(tmp_path, bad))
    bad = copy.deepcopy(raw)
    del bad["motors"][1]["gear"]
    with pytest.raises(R.SpecError, match=r"motors\.hip_yaw\.gear: missing"):
        R.load(_write(tmp_path, bad))


def test_committed_copies_follow_the_spec():
    """generated/robot/ holds what the spec says (mtc gen --check covers byte equality; this reads
    the values back independently of the emitter)."""
    rb = R.load()
    doc = json.loads((ROOT / "generated" / "robot" / "cassie_robot.json").read_text())
    assert doc["gear"] == rb.gear and doc["wire_offset"] == rb.wire_offset
    assert doc["protocol"]["structs"]["cassie_out_t"]["size"] == 697
    rs = (ROOT / "generated" / "robot" / "cassie_robot.rs").read_text()
    line = next(l for l in rs.splitlines() if l.startswith("pub const WIRE_OFFSET"))
    vals = [float(x) for x in line.split("=")[1].replace("[", " ").replace("]", " ").replace(";", " ").replace(",", " ").split()]
    assert vals == [v for leg in rb.wire_offset for v in leg]

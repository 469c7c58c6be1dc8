"""The Cassie model: CasADi control model vs MuJoCo, determinism of generated/model/, bad SDF errors."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mtc_codegen.model import cassie, check, generate, mujoco_model, paths

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def models():
    return cassie.load(), mujoco_model.load(meshes=False)


def test_against_mujoco(models):
    cm, mj = models
    err = check.compare(cm, mj, n=30, seed=7, progress=False)
    for k in ["mass", "com", "feet", "mass_matrix", "gravity", "coriolis_gravity", "contact_jacobian", "outputs"]:
        assert err[k] < 1e-6, (k, err[k])
    assert err["closure_m"] < 1e-6
    assert err["closure_velocity"] < 1e-6


def test_drop_keeps_loops_closed(models):
    _, mj = models
    viol, finite = check.drop_test(mj, seconds=1.5)
    assert finite
    assert viol < 1e-3, viol


def test_mass_and_springs_from_sdf(models):
    cm, mj = models
    # DESIGN.md: about 31.9 kg, models differ by up to 1.5 kg
    assert abs(cm.mass - 31.9) < 1.5
    assert abs(float(mj.body_subtreemass[1]) - cm.mass) < 1e-9
    import mujoco
    for s in ("left", "right"):
        shin = mj.jnt_stiffness[mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, s + "_shin")]
        heel = mj.jnt_stiffness[mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, s + "_heel_spring")]
        assert (shin, heel) == (1500.0, 1250.0)


def test_meshes_are_visual_only(models):
    _, mj = models
    with_meshes = mujoco_model.load(meshes=True)
    if paths.mesh_dir() is None:
        pytest.skip("needs the example-robot-data meshes")
    assert with_meshes.nmesh > 0
    assert with_meshes.nbody == mj.nbody and with_meshes.nv == mj.nv
    assert np.allclose(with_meshes.body_mass, mj.body_mass)


def test_derivatives_by_differences(models):
    """Jacobians and Jdot qd of the contact, spring and output Functions against finite differences."""
    cm, mj = models
    rng = np.random.default_rng(3)
    q = check.sample(cm, mj, rng)
    qd = rng.uniform(-1, 1, 20)
    h = 1e-6
    for fn in [cm.springs, cm.outputs["left"], cm.outputs["right"]]:
        y, J, a = (np.array(x) for x in fn(q, qd))
        Jfd = np.column_stack([(np.array(fn(q + h * e, qd)[0]) - np.array(fn(q - h * e, qd)[0])).ravel() / (2 * h) for e in np.eye(20)])
        assert np.abs(J - Jfd).max() < 1e-6 * max(1, np.abs(J).max())
        Jp, Jm = np.array(fn(q + h * qd, qd)[1]), np.array(fn(q - h * qd, qd)[1])
        assert np.allclose(((Jp - Jm) / (2 * h)) @ qd, a.ravel(), atol=1e-5)
    for s in ("left", "right"):
        J, a = (np.array(x) for x in cm.contact[s](q, qd))
        Jp, Jm = np.array(cm.contact[s](q + h * qd, qd)[0]), np.array(cm.contact[s](q - h * qd, qd)[0])
        assert np.allclose(((Jp - Jm) / (2 * h)) @ qd, a.ravel(), atol=1e-5)
    # com velocity is the derivative of the com
    v = np.array(cm.com_vel(q, qd)).ravel()
    assert np.allclose((np.array(cm.com(q + h * qd)) - np.array(cm.com(q - h * qd))).ravel() / (2 * h), v, atol=1e-7)


def test_rigid_four_bar_relation(models):
    """Heel spring rigid: tarsus = -(knee + shin) to within 2e-4 rad in the SDF's angles."""
    cm, _ = models
    for s in ("left", "right"):
        for knee in np.linspace(-1.9, 0.1, 9):
            ql = np.zeros(7)
            ql[3] = knee
            t = check.rigid_tarsus(cm, s, ql)
            assert abs(t + knee) < 2e-4
            ql[5] = t
            assert abs(float(cm.legs[s].heel_phi(ql))) < 1e-12


def test_generation_is_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    generate.generate(a)
    generate.generate(b)
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    assert "cassie.xml" in names and "mtc_model.c" in names
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n
    # and equal to the committed files
    for n in names:
        assert (ROOT / "generated" / "model" / n).read_bytes() == (a / n).read_bytes(), n
    xml = (a / "cassie.xml").read_text()
    assert str(ROOT) not in xml and "/site-packages/" not in xml


def run_gen(tmp_path, sdf):
    env = dict(os.environ, MTC_CASSIE_SDF=str(sdf), PYTHONPATH=str(ROOT / "codegen"))
    return subprocess.run([sys.executable, "-m", "mtc_codegen", "gen", "--root", str(ROOT), "--out", str(tmp_path / "out")],
                          env=env, capture_output=True, text=True)


def test_missing_sdf_is_a_clear_error(tmp_path):
    r = run_gen(tmp_path, tmp_path / "nope.sdf")
    assert r.returncode == 2
    err = [l for l in r.stderr.splitlines() if "error" in l]
    assert len(err) == 1 and "nope.sdf" in err[0] and "not found" in err[0]
    assert not (tmp_path / "out" / "model" / "cassie.xml").exists()


def test_malformed_sdf_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.sdf"
    bad.write_text("<sdf><model><link name='x'>")
    r = run_gen(tmp_path, bad)
    assert r.returncode == 2
    err = [l for l in r.stderr.splitlines() if "error" in l]
    assert len(err) == 1 and "bad.sdf" in err[0] and "malformed" in err[0]


def test_sdf_missing_field_names_it(tmp_path):
    src = paths.sdf_path().read_text()
    i = src.index("<mass>10.33</mass>")
    broken = tmp_path / "nomass.sdf"
    broken.write_text(src[:i] + src[i + len("<mass>10.33</mass>"):])
    r = run_gen(tmp_path, broken)
    assert r.returncode == 2
    err = [l for l in r.stderr.splitlines() if "error" in l]
    assert len(err) == 1 and "pelvis" in err[0] and "mass" in err[0]


def test_mtc_gen_with_a_malformed_sdf_is_one_error_line(tmp_path):
    """Through the CLI: exactly one `mtc: error:` line naming the file, exit 2, generated/ untouched."""
    mtc = ROOT / "target" / "release" / "mtc"
    if not mtc.exists():
        pytest.skip("needs target/release/mtc (cargo build --release)")
    bad = tmp_path / "bad.sdf"
    bad.write_text("<sdf><model><link name='x'>")
    before = (ROOT / "generated" / "model" / "cassie.xml").read_bytes()
    r = subprocess.run([str(mtc), "gen"], env=dict(os.environ, MTC_CASSIE_SDF=str(bad)), capture_output=True, text=True)
    assert r.returncode == 2, r
    err = [l for l in r.stderr.splitlines() if "error" in l]
    assert len(err) == 1 and err[0].startswith("mtc: error: ") and "bad.sdf" in err[0] and "malformed" in err[0], r.stderr
    assert (ROOT / "generated" / "model" / "cassie.xml").read_bytes() == before


def test_show_on_a_closed_pipe_is_quiet():
    """`mtc model show | head -1` exits 0 without a panic."""
    mtc = ROOT / "target" / "release" / "mtc"
    if not mtc.exists():
        pytest.skip("needs target/release/mtc (cargo build --release)")
    r, w = os.pipe()
    os.close(r)  # closed before the command starts: its first write meets the closed pipe
    try:
        p = subprocess.run([str(mtc), "model", "show"], stdout=w, stderr=subprocess.PIPE, timeout=30)
    finally:
        os.close(w)
    err = p.stderr.decode()
    assert p.returncode == 0 and err == "", (p.returncode, err)


def test_mtc_model_check_with_a_missing_sdf_is_one_error_line(tmp_path):
    mtc = ROOT / "target" / "release" / "mtc"
    if not mtc.exists():
        pytest.skip("needs target/release/mtc (cargo build --release)")
    r = subprocess.run([str(mtc), "model", "check", "--n", "3"], env=dict(os.environ, MTC_CASSIE_SDF=str(tmp_path / "nope.sdf")),
                       capture_output=True, text=True)
    assert r.returncode == 2, r
    err = [l for l in r.stderr.splitlines() if "error" in l]
    assert len(err) == 1 and err[0].startswith("mtc: error: ") and "nope.sdf" in err[0] and "not found" in err[0], r.stderr
    assert r.stdout == ""

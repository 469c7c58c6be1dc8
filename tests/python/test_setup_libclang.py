"""scripts/find-libclang: what bindgen loads is libclang.so* / libclang-N.so*, never libclang-cpp."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIND = ROOT / "scripts" / "find-libclang"


def run(root):
    return subprocess.run([str(FIND), str(root)], capture_output=True, text=True)


def touch(root, rel):
    p = root / rel
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_bytes(b"")
    return p


def test_only_libclang_cpp_is_missing(tmp_path):
    touch(tmp_path, "usr/lib/llvm-14/lib/libclang-cpp.so.14")
    touch(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-cpp.so.14")
    r = run(tmp_path)
    assert r.returncode == 1
    assert r.stdout.strip() == "missing"


def test_empty_root_is_missing(tmp_path):
    r = run(tmp_path)
    assert (r.returncode, r.stdout.strip()) == (1, "missing")


def test_versioned_libclang_is_found(tmp_path):
    touch(tmp_path, "usr/lib/llvm-14/lib/libclang-cpp.so.14")
    p = touch(tmp_path, "usr/lib/llvm-14/lib/libclang-14.so.1")
    r = run(tmp_path)
    assert r.returncode == 0
    assert r.stdout.strip() == str(p)


def test_plain_libclang_in_multiarch_is_found(tmp_path):
    p = touch(tmp_path, "usr/lib/x86_64-linux-gnu/libclang.so.1")
    r = run(tmp_path)
    assert (r.returncode, r.stdout.strip()) == (0, str(p))


def test_setup_uses_the_detection():
    text = (ROOT / "scripts" / "setup").read_text()
    assert "scripts/find-libclang" in text
    assert "libclang*.so*" not in text  # the old glob that matched libclang-cpp

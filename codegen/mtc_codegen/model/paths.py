"""Where the installed Cassie description lives (example-robot-data 6.0.0, cmeel layout)."""
import os
import site
import sys
from pathlib import Path

REL = Path("cmeel.prefix/share/example-robot-data/robots/cassie_description")


def description_dir():
    """The `cassie_description` folder of the installed package, or None."""
    cands = []
    try:
        cands += site.getsitepackages()
    except AttributeError:
        pass
    cands += [p for p in sys.path if p.endswith("site-packages")]
    for sp in cands:
        d = Path(sp) / REL
        if d.is_dir():
            return d
    return None


def sdf_path():
    """The SDF the generator reads: `$MTC_CASSIE_SDF`, else the package's `robots/cassie_v2.sdf`."""
    env = os.environ.get("MTC_CASSIE_SDF")
    if env:
        return Path(env)
    d = description_dir()
    return (d / "robots" / "cassie_v2.sdf") if d else Path("<example-robot-data not installed>/cassie_v2.sdf")


def mesh_dir():
    """The package's meshes/ folder, or None when absent."""
    d = description_dir()
    return (d / "meshes") if d and (d / "meshes").is_dir() else None

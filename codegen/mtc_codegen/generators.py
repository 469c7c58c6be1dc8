"""The registry of generators run by `mtc gen` (through `python -m mtc_codegen gen`).

A generator is a module with either or both of:

- `generate_terrain(gait_path: Path, out_dir: Path, terrain: str)`: writes the files of one
  terrain into `out_dir` (= `generated/<terrain>/`), from the gait library `gait_path`
  (= `trajectories/<terrain>.json`).
- `generate_global(root: Path, out_dir: Path)`: writes files not tied to a terrain
  (`out_dir` = `generated/`, e.g. into `generated/model/`).

Each must be deterministic (byte-identical output for the same inputs), open every file with
`mtc_codegen.banner.banner(...)`, and write nothing outside its folder.
"""

# Module names under mtc_codegen, run in this order.
GENERATORS = [
    "robot",
    "model",
    "terrain",
    "mpc",
]

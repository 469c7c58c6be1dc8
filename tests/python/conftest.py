"""Test session set-up: the generator's CPU-neutral NumPy/OpenBLAS settings, before NumPy loads.

Importing the package sets them (see `mtc_codegen.CPU_NEUTRAL_ENV`); importing it first here makes
them hold for every test module, also those that import NumPy before the generator."""
import mtc_codegen  # noqa: F401

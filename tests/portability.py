"""Run the test suite as if on another x86-64 CPU (docs/testing.md, "Portability").

    python tests/portability.py [--profile avx2|sse|all] [PYTEST ARGS ...]

A test that holds only on the developer's CPU shows here: each profile sets what picks
the floating-point code paths, for this process and every subprocess and worker:

- ``avx2``: numpy without its AVX-512 kernels (NPY_DISABLE_CPU_FEATURES), OpenBLAS's
  Haswell kernels (OPENBLAS_CORETYPE), as on a machine without AVX-512.
- ``sse``: numpy's baseline only (no AVX2/AVX-512 dispatch), OpenBLAS's Sandybridge
  kernels (no FMA), glibc's libm without its FMA/AVX2 variants (GLIBC_TUNABLES), as on
  an older CPU.

Every one of these changes last bits (numpy's SIMD arccos and libm's acos differ for ~9 %
of inputs; FMA and non-FMA BLAS and libm kernels too), never a discrete result. The
suite must pass under each, as it must on any machine. Set the variables by hand for
other combinations; numpy names its features differently across versions, so the
disable lists are taken from the installed numpy build.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# glibc >= 2.33 names these AVX2/FMA, older ones AVX2_Usable/FMA_Usable; unknown names are ignored
NO_FMA_LIBM = "glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA"


def _umath():
    try:
        from numpy._core import _multiarray_umath
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath
    return _multiarray_umath


def dispatch_targets() -> list[str]:
    """The SIMD targets this numpy build can dispatch to, by the names it uses (whatever
    this CPU has and this process's NPY_DISABLE_CPU_FEATURES leaves on)."""
    return list(_umath().__cpu_dispatch__)


def enabled_targets() -> list[str]:
    """The dispatch targets this process uses: on this CPU and not disabled."""
    features = _umath().__cpu_features__
    return [f for f in dispatch_targets() if features.get(f)]


def profile_env(name: str) -> dict[str, str]:
    """The environment variables of one profile (see the module docstring)."""
    targets = dispatch_targets()
    if name == "avx2":
        return {"NPY_DISABLE_CPU_FEATURES": " ".join(f for f in targets if "512" in f or f == "X86_V4"),
                "OPENBLAS_CORETYPE": "Haswell"}
    if name == "sse":
        return {"NPY_DISABLE_CPU_FEATURES": " ".join(targets), "OPENBLAS_CORETYPE": "Sandybridge",
                "GLIBC_TUNABLES": NO_FMA_LIBM}
    raise ValueError(f"unknown profile {name!r}: avx2, sse or all")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--profile", default="all", choices=("avx2", "sse", "all"))
    args, pytest_args = p.parse_known_args(argv)
    worst = 0
    for name in (("avx2", "sse") if args.profile == "all" else (args.profile,)):
        env = profile_env(name)
        print(f"== profile {name}: " + " ".join(f"{k}='{v}'" for k, v in env.items()), flush=True)
        paths = [str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])
        full = {**os.environ, **env, "PYTHONPATH": os.pathsep.join(paths)}
        rc = subprocess.call([sys.executable, "-m", "pytest", *pytest_args], cwd=ROOT, env=full)
        print(f"== profile {name}: exit status {rc}", flush=True)
        worst = worst or rc
    return worst


if __name__ == "__main__":
    sys.exit(main())

"""tests/portability.py: its profiles do take numpy off its AVX-512 (or all its SIMD)
kernels, in the processes the suite starts, whatever profile this test itself runs in."""
import os
import subprocess
import sys
from pathlib import Path

import portability

TESTS = str(Path(portability.__file__).parent)
SHOW = ("import sys; sys.path.insert(0, sys.argv[1]); import portability; "
        "print(' '.join(portability.enabled_targets()))")


def _enabled_under(env_vars: dict[str, str]) -> list[str]:
    env = {**os.environ, **env_vars}
    return subprocess.run([sys.executable, "-c", SHOW, TESTS], env=env, capture_output=True, text=True,
                          check=True).stdout.split()


def test_the_sse_profile_leaves_numpy_its_baseline_only():
    assert _enabled_under(portability.profile_env("sse")) == []
    assert "FMA" in portability.profile_env("sse")["GLIBC_TUNABLES"]


def test_the_avx2_profile_takes_away_avx512_only():
    on_this_cpu = _enabled_under({"NPY_DISABLE_CPU_FEATURES": ""})
    assert _enabled_under(portability.profile_env("avx2")) == [
        f for f in on_this_cpu if "512" not in f and f != "X86_V4"]

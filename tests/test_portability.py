"""tests/portability.py: its profiles do take numpy off its AVX-512 (or all its SIMD)
kernels, in the processes the suite starts."""
import os
import subprocess
import sys
from pathlib import Path

import portability

TESTS = str(Path(portability.__file__).parent)
SHOW = ("import sys; sys.path.insert(0, sys.argv[1]); import portability; "
        "print(' '.join(portability.dispatched_features()))")


def _dispatched_under(profile: str) -> list[str]:
    env = {**os.environ, **portability.profile_env(profile)}
    return subprocess.run([sys.executable, "-c", SHOW, TESTS], env=env, capture_output=True, text=True,
                          check=True).stdout.split()


def test_the_sse_profile_leaves_numpy_its_baseline_only():
    assert _dispatched_under("sse") == []
    assert "FMA" in portability.profile_env("sse")["GLIBC_TUNABLES"]


def test_the_avx2_profile_takes_away_avx512_only():
    kept = _dispatched_under("avx2")
    assert not any("512" in f or f == "X86_V4" for f in kept)
    assert set(kept) == {f for f in portability.dispatched_features() if "512" not in f and f != "X86_V4"}

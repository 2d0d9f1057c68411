"""The peer loop of the benchmarks computes the same thing in every implementation.

Nothing here is timed: the benchmark's speed figures are only meaningful if the loops
agree, and that is what these tests check, on a short run.
"""
import numpy as np
import pytest
import scipy.signal

import peer

TICKS = 300


@pytest.fixture(scope="module")
def plain():
    return peer.plain_python(TICKS, record=True)


@pytest.mark.parametrize("vector", [True, False], ids=["vector", "scalar"])
def test_the_compiled_loops_agree_with_the_plain_loop(vector):
    # a tick per run (the per-tick outputs) is too short a chunk to compile: whole runs here
    pytest.importorskip("numba")
    for ticks in (TICKS, 2 * TICKS + 17):
        loop = peer.FrameworkLoop(vector, True)
        states, _ = loop.run(ticks)
        assert loop.engine.jit_refusal == "" and loop.engine.kernels._plan is not None
        assert np.max(np.abs(states - peer.plain_python(ticks)[0])) <= peer.TOLERANCE


@pytest.mark.parametrize("vector", [True, False], ids=["vector", "scalar"])
def test_framework_loops_agree_with_the_plain_loop(plain, vector):
    loop = peer.FrameworkLoop(vector, False)
    states, ys = loop.run(TICKS, True)
    assert len(ys) == TICKS
    assert np.max(np.abs(np.array(ys) - np.array(plain[1]))) <= peer.TOLERANCE
    assert np.max(np.abs(states - plain[0])) <= peer.TOLERANCE


def test_framework_vector_has_10_blocks_and_scalar_40():
    assert len(peer.FrameworkLoop(True).engine.components) == 10
    assert len(peer.FrameworkLoop(False).engine.components) == 40


def test_plain_loop_is_the_issue_s_loop(plain):
    # an independent computation: the closed loop as one state space over scipy's matrices
    k = peer.coefficients()
    la, lb, lc, ld = scipy.signal.tf2ss(*scipy.signal.butter(2, peer.CUTOFF, fs=1 / peer.DT))
    a = np.array([[0.0, 1.0], [-peer.STIFFNESS / peer.MASS, -peer.DAMPING / peer.MASS]])
    pa, pb, pc, _, _ = scipy.signal.cont2discrete((a, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]),
                                                  np.zeros((1, 1))), peer.DT, "zoh")
    assert k["pa12"] == pa[0, 1] and k["ld"] == ld[0, 0]
    states, ys = plain
    for c, r in enumerate(peer.REFERENCES):
        xp, xi, z, f = np.zeros(2), 0.0, np.zeros(2), 0.0
        for t in range(TICKS):
            xp = pa @ xp + pb[:, 0] * f
            y = pc[0] @ xp
            assert abs(y - ys[t][c]) < 1e-12
            e = r - y
            u = peer.KP * e + peer.KI * xi
            xi += peer.DT * e
            w = lc[0] @ z + ld[0, 0] * u
            z = la @ z + lb[:, 0] * u
            f = float(np.clip(peer.GAIN * w, -peer.LIMIT, peer.LIMIT))
        assert np.allclose(states[c], [xp[0], xp[1], xi, z[0], z[1]], rtol=0, atol=1e-12)


def test_the_loop_tracks_its_references():
    states, ys = peer.plain_python(5000)
    assert np.allclose(states[:, 0], peer.REFERENCES, atol=0.05)


def test_compare_names_the_implementation_that_differs():
    good = np.zeros((4, 5))
    with pytest.raises(AssertionError, match="framework_vector differs"):
        peer.compare({"plain_python": good, "framework_vector": good + 1e-9})


def test_bdsim_agrees_when_installed(plain):
    pytest.importorskip("bdsim")
    for vector in (True, False):
        states, ys = peer.bdsim_runner(vector)(TICKS, True)
        assert np.max(np.abs(np.array(ys) - np.array(plain[1]))) <= peer.TOLERANCE
        assert np.max(np.abs(states - plain[0])) <= peer.TOLERANCE

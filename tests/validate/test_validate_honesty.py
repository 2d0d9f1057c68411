"""Honesty about what the data can tell (issue 13, item 3): standard errors that hold, and
"not separable from this data" where two causes are the same function on this log."""

from dataclasses import replace

import numpy as np

from validate.axis import diagnose_axis
from validate.closed_loop import Controller, Reference, Rig, simulate
from validate.family import TUNING, draw_case
from validate.model import EffortModel

FAMILY = replace(TUNING, duration=(10.0, 10.0), magnitude=(0.1, 0.5))


def findings(case):
    report, _, _ = diagnose_axis(case.data, case.nominal)
    return {f["cause"]: f for f in report["findings"]}


def test_parameter_errors_are_within_a_few_standard_errors():
    z = []
    for seed, cause in ((21, "inertia_error"), (22, "gravity_error"), (23, "viscous_friction"),
                        (24, "load_proportional_friction")):
        case = draw_case(FAMILY, seed, (cause,))
        found = findings(case)[cause]
        for name, true in case.effects[0].truth.items():
            error = found["uncertainty"][name]
            assert error > 0.0
            z.append(abs(found["parameters"][name] - true) / error)
    # 4 sigma: the noise model is an estimate, and the effort noise is not all white
    assert max(z) < 4.0, z


def test_an_offset_is_not_separable_from_per_direction_friction():
    case = draw_case(FAMILY, 31, ("offset",))
    found = findings(case)
    offset = found["offset"]
    assert "asymmetric_friction" in offset["evidence"]["not_separable_from"]
    split = offset["evidence"]["offset_split"]
    assert split["moving_samples"]["positive"] > 0 and split["moving_samples"]["negative"] > 0
    assert "verdict" in split


def _inertia_error_on_a_sine(hz: float, seconds: float, noise: float) -> dict:
    """A 50 % inertia error on a viscous axis following a sine: the inertia term is
    dJ qdd, a delay d adds b d qdd + J d qddd, so a delay of dJ / b is the same effort
    but for a term J w / b of it in quadrature, which the noise hides on a slow sine."""
    fs = 1000.0
    t = np.arange(0.0, seconds, 1.0 / fs)
    w = 2 * np.pi * hz
    ref = Reference(t, 0.8 * np.sin(w * t), 0.8 * w * np.cos(w * t), -0.8 * w * w * np.sin(w * t))
    nominal = EffortModel(inertia=0.05, viscous=1.0, delay=0.5 / fs)
    loop = Controller(kind="pid", kp=0.05 * 40**2, kd=2 * 0.05 * 40, ki=10.0, d_filter=1 / 400,
                      gravity_ff=False, model=nominal)
    sim = simulate(replace(nominal, inertia=0.075), ref, loop,
                   Rig(resolution=1e-5, effort_noise=noise), seed=3)
    report, _, _ = diagnose_axis(sim.data, nominal)
    found = {f["cause"]: f for f in report["findings"]}
    assert set(found) == {"inertia_error"}, report["findings"]
    assert abs(found["inertia_error"]["parameters"]["inertia"] - 0.075) < 0.075 * 0.2
    return found["inertia_error"]["evidence"]


def test_inertia_and_delay_are_not_separable_at_low_excitation():
    # 0.05 Hz: the quadrature part, J w / b of the effect, is 1 % of it, under the noise
    assert "time_delay" in _inertia_error_on_a_sine(0.05, 30.0, 0.005)["not_separable_from"]


def test_inertia_and_delay_are_separable_when_the_motion_says_so():
    # 0.3 Hz and little noise: the quadrature part (10 % of the effect) is plain
    assert "time_delay" not in _inertia_error_on_a_sine(0.3, 12.0, 2e-4)["not_separable_from"]


def test_a_gravity_error_says_whether_it_is_a_mass_error():
    for seed, kind in ((51, None), (52, None), (53, None)):
        case = draw_case(FAMILY, seed, ("gravity_error",))
        gravity = findings(case)["gravity_error"]
        verdict = gravity["evidence"].get("mass_or_amplitude")
        if case.effects[0].kind == "com_angle" or verdict is None:
            continue
        assert isinstance(verdict["separable"], bool) and verdict["verdict"]
        if verdict["separable"] and case.effects[0].kind == "amplitude":
            assert abs(verdict["inertia_change"]) < 2 * verdict["inertia_error"] + 1e-12

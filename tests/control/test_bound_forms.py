"""The compiled, bound samplers (`Controller.bind`) against the readable laws (`update`).

`ReferenceModelController.update` and `MRAC.update` are the lecture's equations in numpy
(seed 000 (5.11), (5.14), §5.3); their `bind` runs the same arithmetic compiled
(app.control.kernels) on live arrays, as the real-time loop does. Here both are driven
with the same measurements and must give the same plant input and signals, bit for bit,
sample after sample: random states far from equilibrium (gains driven into their bounds),
samples at rest (no Coulomb direction), both rules and kinds, drive and torque robots.
`RobotModel.bind_inverse` is held to `RobotModel.inverse` the same way.
(tests/sim/test_loop.py runs both paths through whole closed-loop runs.)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.control.base import Measurement, Setpoint
from app.control.model import RobotModel
from app.control.mrac import MRAC, SingleAxisModel
from app.control.reference_model import ReferenceModelController
from app.robots import load


def no_coulomb(name: str):
    robot = load(name)
    return replace(robot, drive=replace(robot.drive, F_c=np.zeros(robot.n)))


MODELS = {  # a drive with Coulomb friction, a drive without, a torque plant
    "articulated-6r": RobotModel(load("articulated-6r")),
    "articulated-6r-viscous": RobotModel(no_coulomb("articulated-6r")),
    "planar-2r": RobotModel(load("planar-2r")),
}


def _assert_same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def _drive_both(make, n: int, samples, *, at_rest=()) -> int:
    """Run controller ``make()`` by `update` and a twin by its bound sampler over the
    ``samples`` ((q, qd, ref) per sample); assert u and every signal equal at each."""
    readable, bound_ctrl = make(), make()
    q, qd, u = np.zeros(n), np.zeros(n), np.zeros(n)
    first_q, first_qd, _ = samples[0]
    for c in (readable, bound_ctrl):
        c.reset(Measurement(0.0, first_q, first_qd))
    sample = bound_ctrl.bind(q, qd, u)
    assert sample is not None
    for k, (q_k, qd_k, ref) in enumerate(samples):
        if k in at_rest:
            qd_k = np.zeros(n)
        t = k * readable.dt
        u_readable = readable.update(Measurement(t, q_k.copy(), qd_k.copy()), ref)
        q[:], qd[:] = q_k, qd_k
        sample(t, ref)
        np.testing.assert_array_equal(u, u_readable, err_msg=f"u at sample {k}")
        _assert_same(bound_ctrl.signals(), readable.signals())
    return k + 1


def _random_samples(rng, n: int, count: int, scale: float) -> list:
    out = []
    for _ in range(count):
        q, qd, q_d, qd_d, qdd_d = rng.normal(size=(5, n)) * scale
        out.append((q, qd, Setpoint(q_d, qd_d, qdd_d)))
    return out


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("kind, pt1_qd", [("PT2", "difference"), ("PT1", "difference"),
                                          ("PT1", "setpoint")])
def test_reference_model_bound_sample_is_its_update_bit_for_bit(model, kind, pt1_qd):
    m = MODELS[model]
    n = m.n
    rng = np.random.default_rng(3)
    T, d = np.linspace(0.03, 0.3, n), np.linspace(0.4, 1.6, n)

    def make():
        return ReferenceModelController(m, kind=kind, T=T, d=d, pt1_qd=pt1_qd, dt=2e-3)

    samples = _random_samples(rng, n, 30, 0.7)
    assert _drive_both(make, n, samples, at_rest={0, 7, 8}) == 30


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("options", [{}, {"rule": "mit"}, {"mu": 2.0, "gravity": True},
                                     {"rule": "mit", "mu": 30.0, "adapt": False},
                                     {"K_P_max": 2.0, "K_V_min": 0.5, "K_V_max": 0.6,
                                      "gamma_P": 1e4, "gamma_V": 1e3}])
def test_mrac_bound_sample_is_its_update_bit_for_bit(model, options):
    m = MODELS[model]
    n = m.n
    rng = np.random.default_rng(4)

    def make():
        return MRAC(m, T=0.08, d=0.8, **options)

    samples = _random_samples(rng, n, 40, 0.5)
    assert _drive_both(make, n, samples, at_rest={0, 3}) == 40


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 7), mit=st.booleans(), adapt=st.booleans(),
       mu=st.sampled_from([0.0, 0.5, 30.0]), seed=st.integers(0, 2**31 - 1))
def test_mrac_bound_sample_is_its_update_on_random_axes(n, mit, adapt, mu, seed):
    """Random inertias, friction, reference models and gain bounds; large steps push the
    gains past both bounds."""
    rng = np.random.default_rng(seed)
    model = SingleAxisModel(10.0 ** rng.uniform(-2, 2, n), rng.uniform(0.0, 2.0, n))
    T, d = rng.uniform(0.02, 0.5, n), rng.uniform(0.3, 2.0, n)
    gain = 10.0 ** rng.uniform(0, 5)
    K_P0 = model.M_diag / T**2

    def make():
        return MRAC(model, T=T, d=d, gamma_P=gain, gamma_V=gain / 10.0, mu=mu,
                    rule="mit" if mit else "lyapunov", adapt=adapt,
                    K_P_min=0.5 * K_P0, K_P_max=2.0 * K_P0, K_V_min=-0.1, K_V_max=5.0)

    samples = _random_samples(rng, n, 12, 1.0)
    _drive_both(make, n, samples, at_rest={0})


@pytest.mark.parametrize("model", list(MODELS))
def test_bound_inverse_model_is_inverse_bit_for_bit(model):
    m = MODELS[model]
    n = m.n
    rng = np.random.default_rng(5)
    q, qd, out = np.zeros(n), np.zeros(n), np.zeros(n)
    inverse = m.bind_inverse(q, qd, out)
    for k in range(6):
        q[:], qd[:] = rng.normal(size=(2, n))
        if k == 0:
            qd[:] = 0.0
        qdd = rng.normal(size=n) * 5.0
        inverse(qdd, None)
        np.testing.assert_array_equal(out, m.inverse(q, qd, qdd))
        sigma = np.sign(rng.normal(size=n))    # a direction the caller computed itself
        inverse(qdd, sigma)
        np.testing.assert_array_equal(out, m.inverse(q, qd, qdd, sigma))

"""The live plots' ring buffer: a window in time order, and the trails' last seconds, after it wraps."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vbic_demo.web.panel.plots import History


def _sample(t: float, spatial: bool = False) -> SimpleNamespace:
    x, xo = (np.cos(t), np.sin(t)), (2.0 + t, -t)
    if spatial:
        x, xo = (*x, 0.5 * t), (*xo, -0.5 * t)
    return SimpleNamespace(
        t=t, x_ee_world=x, x_obj_world=xo, x_ideal_world=x, f_virtual=(0.0,) * len(x), mo_diag=(1.0,),
        bo_diag=(2.0,), ko_diag=(3.0,), x_obj_seen_world=xo,
    )  # fmt: skip


@pytest.mark.parametrize("pushed", [7, 40, 250, 613])  # before, at and past the ring's wrap (capacity 100)
@pytest.mark.parametrize("spatial", [False, True])
def test_trails_are_the_last_seconds_of_samples_oldest_first(pushed, spatial):
    history, period = History(100), 1.0 / 32.0  # (binary-exact times: the 1 s boundary is a sample)
    samples = [_sample(k * period, spatial) for k in range(pushed)]
    for s in samples:
        history.push(s)
    kept = samples[-100:]
    assert np.allclose(history.window()[:, 0], [s.t for s in kept])
    dim = 3 if spatial else 2
    ee, obj = history.trails(1.0, dim)
    last = [s for s in kept if s.t >= kept[-1].t - 1.0]  # (1 s at 32 Hz: 33 samples, or fewer)
    assert len(last) == min(33, pushed)
    np.testing.assert_allclose(ee, [s.x_ee_world for s in last], atol=1e-15)
    np.testing.assert_allclose(obj, [s.x_obj_world for s in last], atol=1e-15)


def test_no_samples_no_trails_and_a_clear_starts_again():
    history = History(10)
    ee, obj = history.trails(3.0)
    assert ee.shape == obj.shape == (0, 2)
    for k in range(15):
        history.push(_sample(k * 0.04))
    history.clear()
    history.push(_sample(0.0))
    ee, _ = history.trails(3.0)
    np.testing.assert_allclose(ee, [(1.0, 0.0)])

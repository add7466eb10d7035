"""``run_case``'s ``observe``: every step's sample, in order, is the state its CSV row holds."""

import numpy as np

from vbic_demo.run import runner
from vbic_demo.scenario import preset


def test_observe_sees_every_row_in_order():
    case = preset.load("fig9").cases[0]
    seen = []
    result = runner.run_case(case, duration=0.2, observe=lambda k, s: seen.append((k, s)))
    assert [k for k, _ in seen] == list(range(len(result.data)))
    t = np.array([s.t for _, s in seen])
    np.testing.assert_allclose(t, result.column("t"))
    np.testing.assert_allclose(np.diff(t), case.dt, rtol=1e-9)  # one sample per control period
    x = np.array([s.x_ee_world for _, s in seen])
    np.testing.assert_allclose(x[:, 0], result.column("x"))
    np.testing.assert_allclose(x[:, 1], result.column("y"))
    q = np.array([np.array(s.q) for _, s in seen])
    np.testing.assert_allclose(q, result.data[:, [result.columns.index(f"q{i + 1}") for i in range(q.shape[1])]])

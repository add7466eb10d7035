"""Parameters are truly frozen: every array a preset case holds is read-only, so nothing derived from
it (the loop's cached R(phi) M_o, M_e^-1, (M_e + M_o)^-1 ...) can go stale."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vbic_demo.scenario import preset
from vbic_demo.scenario.params import ControlParams, EndpointImpedance, VirtualImpedance
from vbic_demo.scenario.resources import preset_names


def arrays(obj, path="case"):
    """Every numpy array reachable through dataclass fields and tuples, with where it is."""
    if isinstance(obj, np.ndarray):
        yield path, obj
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from arrays(getattr(obj, f.name), f"{path}.{f.name}")
    elif isinstance(obj, tuple):
        for i, item in enumerate(obj):
            yield from arrays(item, f"{path}[{i}]")


@pytest.mark.parametrize("name", preset_names())
def test_every_array_of_every_preset_case_is_read_only(name):
    for case in preset.load(name).cases:
        found = list(arrays(case))
        assert len(found) >= 5  # q0, M_e, B_e, K_e, X_d at least
        for where, array in found:
            assert not array.flags.writeable, where
            with pytest.raises(ValueError, match="read-only"):
                array.flat[0] = 5.0


def test_the_cached_products_cannot_go_stale():
    """The issue's example: params.endpoint.M[0, 0] = 5 used to leave the cached M_e (params.me) at 1 kg."""
    params = preset.load("fig5").base.params
    with pytest.raises(ValueError):
        params.endpoint.M[0, 0] = 5.0
    assert params.me[0] == params.endpoint.M[0, 0] == 1.0
    # an array handed to a parameter set is copied: changing the caller's array changes nothing
    m_e = np.diag([1.0, 1.0])
    endpoint = EndpointImpedance(m_e, np.diag([20.0, 20.0]), np.diag([100.0, 100.0]))
    virtual = VirtualImpedance(0.3, np.diag([0.5, 0.5]), np.diag([10.0, 10.0]), np.diag([50.0, 50.0]))
    built = ControlParams(endpoint, virtual)
    m_e[0, 0] = 5.0
    assert built.endpoint.M[0, 0] == built.me[0] == 1.0
    assert built.m_total_inv[0] == pytest.approx(1.0 / 1.5)  # (M_e + M_o)^-1 with the values it was given

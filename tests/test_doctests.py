"""The numpydoc Examples of every package run and give what they print."""

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import periodic_flight

PACKAGES = ("ltp", "shooting", "aero", "cfd", "flight")
MODULES = ["periodic_flight", "periodic_flight._memo", "periodic_flight._frozen",
           "periodic_flight._quadrature"] + [
    # import_module: the attribute ``periodic_flight.ltp`` is the factory of the same name
    m.name for p in PACKAGES for m in pkgutil.walk_packages(
        importlib.import_module(f"periodic_flight.{p}").__path__, f"periodic_flight.{p}.")]


def test_every_package_is_collected():
    assert {m.split(".")[1] for m in MODULES if m.count(".")} >= set(PACKAGES)
    assert len(MODULES) > 40 and periodic_flight.__name__ in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_examples(name):
    module = importlib.import_module(name)
    with np.printoptions(legacy="1.25"):
        result = doctest.testmod(
            module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
        )
    assert result.failed == 0

"""Every docstring example in the installed package runs and prints what it shows."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import gridbridge
import polyplan

MODULES = sorted(
    m.name
    for pkg in (polyplan, gridbridge)
    for m in pkgutil.walk_packages(pkg.__path__, prefix=pkg.__name__ + ".")
    if not m.name.endswith("__main__")
) + ["gridbridge", "polyplan"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"


def test_public_names_have_examples():
    missing = [n for n in ("PolygonMap", "VisibilityGraph", "PlanResult", "shortest_path",
                           "random_world")
               if ">>>" not in (getattr(polyplan, n).__doc__ or "")]
    assert not missing, f"public names without a docstring example: {missing}"

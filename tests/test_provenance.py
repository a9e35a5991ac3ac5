"""The solver version, the solve config hash, and which stored points are valid."""

import shutil

import h5py
import pytest

from gallop import provenance as prov
from gallop.config import merge

CODE = '''"""Module docstring."""
import math


def f(x):
    """Docstring."""
    # a comment
    y = "text".upper()  # trailing comment

    return math.sqrt(x) + len(y) + len(f"{x:.2f}")
'''


def test_code_tokens_ignore_prose_not_code():
    base = prov.code_tokens(CODE)
    prose = CODE.replace("Docstring.", "Another docstring,\n    two lines.").replace(
        "# a comment", "# another\n    # comment\n") + "\n\n# the end\n"
    assert prov.code_tokens(prose) == base
    assert '"text"' in base and "Docstring" not in base  # a string in an expression stays
    for edit in (CODE.replace("sqrt", "exp"), CODE.replace(".2f", ".3f"),
                 CODE.replace("    return", "    y = y\n    return")):
        assert prov.code_tokens(edit) != base


def test_solver_version_follows_the_solver_modules(tmp_path, monkeypatch):
    pkg = tmp_path / "gallop"
    shutil.copytree(prov.PACKAGE_DIR, pkg)
    monkeypatch.setattr(prov, "PACKAGE_DIR", pkg)
    prov.solver_version.cache_clear()
    try:
        base = prov.solver_version()
        (pkg / "figures.py").write_text("x = 1\n")  # not a solver module
        (pkg / "solve.py").write_text((pkg / "solve.py").read_text() + "\n# a remark\n")
        prov.solver_version.cache_clear()
        assert prov.solver_version() == base
        (pkg / "solve.py").write_text((pkg / "solve.py").read_text() + "\nEXTRA = 1\n")
        prov.solver_version.cache_clear()
        assert prov.solver_version() != base
    finally:
        prov.solver_version.cache_clear()


def test_solve_config_hash(config):
    base = prov.solve_config_hash(config)
    for same in ({"simulation": {"strides": 3}}, {"speeds": {"stop": 5.0}},
                 {"solver": {"print_level": 5}}, {"validation": {"torso_speed": 4.0}}):
        assert prov.solve_config_hash(merge(config, same)) == base, same
    for other in ({"grid": {"intervals_single": 12}}, {"model": {"imu_inertia": 0.0}},
                  {"verify": {"foot_slip": 2e-3}}, {"guess": {"mirror_twin": False}}):
        assert prov.solve_config_hash(merge(config, other)) != base, other


def _stored(path, provenance):
    path.parent.mkdir(parents=True, exist_ok=True)
    import json

    with h5py.File(path, "w") as h5:
        h5.attrs["provenance"] = json.dumps(provenance)


@pytest.mark.parametrize("edit, state", [
    ({}, "valid"),
    ({"solver_version": "0123456789abcdef"}, "solver version 0123456789abcdef"),
    ({"config_hash": "fedcba9876543210"}, "solve config fedcba9876543210"),
])
def test_stored_point_state(tmp_path, config, edit, state):
    path = tmp_path / "v2.00.h5"
    assert prov.stored_point_state(path, config) == "missing"
    _stored(path, dict(prov.provenance(config), **edit))
    assert prov.stored_point_state(path, config).startswith(state)


def test_unreadable_point_is_stale(tmp_path, config):
    path = tmp_path / "v2.00.h5"
    path.write_text("not HDF5")
    assert prov.stored_point_state(path, config).startswith("unreadable")

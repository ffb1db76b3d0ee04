"""Package-level facts: one version, the private module, the exception classes."""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

import partgrasp
from partgrasp import _core


def test_one_version_everywhere():
    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    declared = tomllib.loads(pyproject.read_text())["project"]["version"]
    assert partgrasp.__version__ == declared
    assert _core.__version__ == declared
    assert metadata.version("partgrasp") == declared


def test_core_is_private_and_inside_the_package():
    assert _core.__name__ == "partgrasp._core"
    assert Path(_core.__file__).parent == Path(partgrasp.__file__).parent


def test_public_names_exist():
    for name in partgrasp.__all__:
        assert hasattr(partgrasp, name), name


def test_cpp_errors_arrive_as_project_exceptions(cube):
    import pytest

    from partgrasp._core import mesh as cm

    opts = cm.SimplifyOptions()
    with pytest.raises(partgrasp.InvalidInputError) as info:
        cm.simplify_mesh(cube.vertices, cube.faces, opts)
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, partgrasp.PartgraspError)


def test_atomic_writes_get_the_usual_file_mode(tmp_path):
    import os
    import stat

    from partgrasp._io import atomic_write_text

    umask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "r.md", "x")
    finally:
        os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    assert path.read_text() == "x" and list(tmp_path.iterdir()) == [path]

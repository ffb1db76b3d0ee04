"""Shared fixtures: meshes with explicit dtypes, and the SHREC'07 development data by path."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
import trimesh

from partgrasp.mesh import Mesh

# The SHREC'07 models are used in place (no redistribution); PARTGRASP_SHREC_DIR overrides.
SHREC_DIR = Path(
    os.environ.get(
        "PARTGRASP_SHREC_DIR",
        Path(__file__).resolve().parents[2].parent / "shared" / "data" / "shrec07-dev",
    )
)


def shrec_path(model_id: int) -> Path:
    """Path of a SHREC'07 model, skipping the test when the data set is absent."""
    path = SHREC_DIR / "off" / f"{model_id}.off"
    if not path.is_file():
        pytest.skip(f"SHREC'07 development data not found at {SHREC_DIR} (set PARTGRASP_SHREC_DIR)")
    return path


@pytest.fixture
def shrec_dir() -> Path:
    if not (SHREC_DIR / "off").is_dir():
        pytest.skip(f"SHREC'07 development data not found at {SHREC_DIR} (set PARTGRASP_SHREC_DIR)")
    return SHREC_DIR


@pytest.fixture
def sphere() -> Mesh:
    tm = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    return Mesh(np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces, dtype=np.int64))


@pytest.fixture
def torus() -> Mesh:
    tm = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3, major_sections=48, minor_sections=24)
    return Mesh(tm.vertices, tm.faces)


@pytest.fixture
def cube() -> Mesh:
    tm = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    return Mesh(tm.vertices, tm.faces)


def fourleg_head_and_tail(parts, ctx, p, neck_base, neck_up_deg, head_dir, head_pitch_deg,
                          tail_base, tail_down_deg):
    """A neck carrying an ellipsoid head, and a tail, for fourlegs the tests build from
    ``partgrasp.objects``' primitives (as its own fourleg builder makes them): the solids, tagged
    "head" (neck and head) and "tail" in ``parts``."""
    from partgrasp import objects

    up = math.radians(neck_up_deg)
    n0 = np.asarray(neck_base, dtype=np.float64)
    n1 = n0 + p["neck_length"] * np.array([math.cos(up), 0.0, math.sin(up)])
    neck = objects._rod(n0, n1, p["neck_radius"], 0.8 * p["neck_radius"], ctx, rounded=True)
    hx = 0.5 * p["head_length"]
    head = objects._ellipsoid(n1 + 0.6 * hx * np.asarray(head_dir, dtype=np.float64),
                              (hx, p["head_radius"], 1.1 * p["head_radius"]), ctx,
                              rot_y_deg=head_pitch_deg)
    solids = parts.add("head", neck, head)
    down = math.radians(tail_down_deg)
    t0 = np.asarray(tail_base, dtype=np.float64)
    t1 = t0 + p["tail_length"] * np.array([-math.cos(down), 0.0, -math.sin(down)])
    solids += parts.add("tail", objects._rod(t0, t1, p["tail_radius"], 0.5 * p["tail_radius"],
                                             ctx, rounded=True))
    return solids

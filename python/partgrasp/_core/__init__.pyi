"""
Private compiled core of partgrasp; use the partgrasp package instead.
"""
from __future__ import annotations
from . import mesh
from . import baselines
from . import geodesic
from . import reeb
from . import physics
from . import matching
from . import grasp
from . import hand
from . import graspmap
from . import collision
from . import planning
__all__: list[str] = ['GeometryError', 'InvalidInputError', 'PartgraspError', 'baselines', 'collision', 'geodesic', 'grasp', 'graspmap', 'hand', 'matching', 'mesh', 'physics', 'planning', 'reeb']
class PartgraspError(Exception):
    pass
class InvalidInputError(PartgraspError, ValueError):
    pass
class GeometryError(InvalidInputError):
    pass
__version__: str = '0.1.0'

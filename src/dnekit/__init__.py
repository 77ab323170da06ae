"""dnekit: dental topography on triangle meshes (ariaDNE, DNE, RFI, OPCR)."""

from .api import measure
from .ariadne import DEFAULT_BANDWIDTHS, AriadneResult, ariadne, truncation_radius
from .clean import CleaningReport, CleanMesh, clean_mesh
from .errors import (
    DnekitError,
    EmptyMeshError,
    InvalidCoordinatesError,
    MeshError,
    MeshReadError,
    NoFacesError,
    ParameterError,
    UnsupportedFormatError,
)
from .formats import load_mesh, save_ply
from .mesh import Mesh

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_BANDWIDTHS",
    "AriadneResult",
    "CleanMesh",
    "CleaningReport",
    "DnekitError",
    "EmptyMeshError",
    "InvalidCoordinatesError",
    "Mesh",
    "MeshError",
    "MeshReadError",
    "NoFacesError",
    "ParameterError",
    "UnsupportedFormatError",
    "ariadne",
    "clean_mesh",
    "load_mesh",
    "measure",
    "save_ply",
    "truncation_radius",
]

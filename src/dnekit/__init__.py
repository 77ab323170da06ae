"""dnekit: dental topography on triangle meshes (ariaDNE, DNE, RFI, OPCR and the rest).

The Python face (docs/python.md): read a mesh (`load_mesh`), measure a table of meshes as
`dnekit metrics` does (`measure`), one metric family (`dne`, `rfi`, `opcr`, `opc`, `slope`,
`arc`, `ariadne`, doolkit's), what a file is (`check`), the preparation steps
(`dnekit.prep`), and the registries plugins extend (`dnekit.metrics.register`,
`dnekit.experiments.register`). The package's layers are described in docs/architecture.md.
"""

import importlib
import sys
import types

from . import _moved
from .api import measure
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
from .families import (
    angularity,
    arc,
    ariadne,
    check,
    dne,
    doolkit_dne,
    elevation,
    elevation_profile,
    gamma,
    hypsodonty,
    inclination,
    opc,
    opcr,
    relief_rate,
    rfi,
    shape_indices,
    slope,
)
from .mesh.clean import CleaningReport, CleanMesh, clean_mesh
from .mesh.core import Mesh
from .mesh.formats import load_mesh, save_ply
from .provenance import __version__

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
    "__version__",
    "angularity",
    "arc",
    "ariadne",
    "check",
    "clean_mesh",
    "dne",
    "doolkit_dne",
    "elevation",
    "elevation_profile",
    "gamma",
    "hypsodonty",
    "inclination",
    "load_mesh",
    "measure",
    "opc",
    "opcr",
    "relief_rate",
    "rfi",
    "save_ply",
    "shape_indices",
    "slope",
    "truncation_radius",
]

# The layers' folders, loaded when first named (`dnekit.prep.decimate(...)` after
# `import dnekit`), so that `import dnekit` stays light.
_SUBPACKAGES = (
    "app",
    "commands",
    "inspection",
    "kernels",
    "mesh",
    "metrics",
    "numerics",
    "prep",
    "study",
)
_FUNCTIONS = frozenset(__all__)


# Names of the face whose modules are loaded when first asked for.
_LAZY = {
    "DEFAULT_BANDWIDTHS": "metrics.ariadne",
    "AriadneResult": "metrics.ariadne",
    "truncation_radius": "metrics.ariadne",
}


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    if name in _SUBPACKAGES:
        return importlib.import_module(f"{__name__}.{name}")
    if name == "experiments":  # the experiments' plugin API, where plugins have found it
        return importlib.import_module(f"{__name__}.study.experiments")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class _Package(types.ModuleType):
    """dnekit's own module type. Importing a module by its old path (``import dnekit.dne``)
    makes Python set the package's attribute of that name to the module; a function of the
    Python face of that name (`dnekit.dne`) is kept instead."""

    def __setattr__(self, name, value):
        if name in _FUNCTIONS and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
_moved.install()

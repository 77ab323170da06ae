"""One function a metric family, for notebooks: `dnekit.dne`, `dnekit.rfi`, `dnekit.opcr`, ...

Each takes a `dnekit.Mesh` or the path of a mesh file and returns the family's own result
object (`DNEResult`, `RFIResult`, ...; a number where the family gives one), with the
family function's options. A mesh object is measured as it is. A file is read as the
program of the chosen convention reads files, as `dnekit metrics` reads it: molaR's and
doolkit's conventions through Rvcg's reading (single precision, duplicate vertices merged,
degenerate and duplicate faces dropped; `dnekit.mesh.rvcg.rvcg_read`), the others as
written. The metrics that need the crown upright take ``orient``: ``"none"`` measures the
surface as it lies (occlusal plane in XY, crown towards +Z), ``"cervix"`` first turns it by
the plane of its cervical margin, as ``--orient cervix`` does.

For a whole table, with every column the command writes, use `dnekit.measure`.
"""

from __future__ import annotations

import importlib
import os
from typing import TYPE_CHECKING

from .errors import ParameterError
from .mesh.core import Mesh
from .presets import ORIENTATIONS, check_choice

if TYPE_CHECKING:  # the families are imported when first used: `import dnekit` stays light
    from .metrics import arc as _arc
    from .metrics import dne as _dne
    from .metrics import opc as _opc
    from .metrics import rfi as _rfi
    from .metrics import slope as _slope

# The footprints of RFI that molaR's and doolkit's conventions compute (read as Rvcg reads).
_RVCG_PROJECTIONS = ("alpha_hull", "concave_hull", "convex_hull")


def surface(mesh: Mesh | str | os.PathLike, rvcg: bool, orient: str = "none") -> Mesh:
    """The surface a family function measures: a mesh as it is, a file read as given or as
    Rvcg reads it (`rvcg`), turned upright by its cervix where `orient` is ``"cervix"``."""
    check_choice("orient", orient, ORIENTATIONS)
    if not isinstance(mesh, Mesh):
        if not isinstance(mesh, str | os.PathLike):
            raise ParameterError(
                f"expected a dnekit.Mesh or a file's path, not {type(mesh).__name__}"
            )
        from .commands.batch import read_mesh

        mesh = read_mesh(os.fspath(mesh), rvcg)
    if orient == "cervix":
        from .mesh.orient import cervix_orientation

        mesh = cervix_orientation(mesh).apply(mesh)
    return mesh


def ariadne(
    mesh,
    bandwidths=None,
    distance: str = "geodesic",
    cut_thresh: float = 0.0,
    tolerance: float | None = None,
    block_size: int | None = None,
    workers: int = 1,
    engine: str = "auto",
    max_seconds: float | None = None,
):
    """ariaDNE at one bandwidth or several (default `DEFAULT_BANDWIDTHS`; a mesh, a
    `CleanMesh` or a file): a tuple of `AriadneResult`, one a bandwidth. The options are
    `dnekit.metrics.ariadne.ariadne`'s (``tolerance`` None: its default).

    Examples
    --------
    >>> import dnekit
    >>> from dnekit.mesh.shapes import hemisphere
    >>> (result,) = dnekit.ariadne(dnekit.Mesh(*hemisphere(8, 24)), 0.08)
    >>> result.bandwidth, result.total > 0
    (0.08, True)
    """
    from .metrics.ariadne import DEFAULT_BANDWIDTHS, DEFAULT_TOLERANCE
    from .metrics.ariadne import ariadne as measured

    if isinstance(mesh, str | os.PathLike):  # a Mesh or a CleanMesh is measured as it is
        mesh = surface(mesh, rvcg=False)
    return measured(
        mesh,
        DEFAULT_BANDWIDTHS if bandwidths is None else bandwidths,
        distance,
        cut_thresh,
        DEFAULT_TOLERANCE if tolerance is None else tolerance,
        block_size,
        workers,
        engine,
        max_seconds,
    )


def dne(mesh, preset: str = "molar", options: _dne.DNEOptions | None = None) -> _dne.DNEResult:
    """DNE as molaR (``"molar"``) or MorphoTester (``"morphotester"``) computes it, or under
    explicit `DNEOptions` (`dnekit.metrics.dne.dne_options`)."""
    from .metrics.dne import dne

    return dne(surface(mesh, rvcg=preset == "molar"), options, preset=preset)


def doolkit_dne(mesh, **options) -> _dne.DoolkitDNEResult:
    """DNE as doolkit 1.42's `dne()` computes it."""
    from .metrics.dne import doolkit_dne

    return doolkit_dne(surface(mesh, rvcg=True), **options)


def rfi(mesh, projection: str = "exact", orient: str = "none", **options) -> _rfi.RFIResult:
    """Relief index with a footprint: ``"exact"``, ``"raster"`` (MorphoTester's),
    ``"alpha_hull"`` (molaR's), ``"concave_hull"`` or ``"convex_hull"`` (doolkit's)."""
    from .metrics.rfi import rfi

    read = surface(mesh, rvcg=projection in _RVCG_PROJECTIONS, orient=orient)
    return rfi(read, projection, **options)


def opcr(mesh, preset: str = "molar", orient: str = "none", **options) -> _opc.OPCRResult:
    """OPCR (the mean OPC over rotations) as molaR, MorphoTester or doolkit computes it."""
    from .metrics.opc import opcr

    read = surface(mesh, rvcg=preset != "morphotester", orient=orient)
    return opcr(read, preset, **options)


def opc(mesh, preset: str = "molar", orient: str = "none", **options) -> _opc.OPCResult:
    """OPC at one orientation (``rotation`` degrees about Z) as molaR, MorphoTester or
    doolkit counts it."""
    from .metrics.opc import opc_count

    read = surface(mesh, rvcg=preset != "morphotester", orient=orient)
    return opc_count(read, preset, **options)


def slope(mesh, preset: str = "molar", orient: str = "none") -> _slope.SlopeResult:
    """Mean face slope in degrees, as molaR (``"molar"``) or doolkit (``"doolkit"``)."""
    from .metrics.slope import slope

    return slope(surface(mesh, rvcg=True, orient=orient), preset)


def arc(mesh, preset: str = "molar", **options) -> _arc.ARCResult:
    """Area-relative curvature as molaR 6.0's `ARC()` computes it."""
    from .metrics.arc import arc

    return arc(surface(mesh, rvcg=True), preset, **options)


def _doolkit(family: str, name: str):
    """doolkit's metric `name` of module `family` for one mesh (a file read as doolkit reads
    it), turned upright on request."""

    def measured(mesh, orient: str = "none", **options):
        function = getattr(importlib.import_module(f"dnekit.metrics.{family}"), name)
        return function(surface(mesh, rvcg=True, orient=orient), **options)

    measured.__name__ = measured.__qualname__ = name
    measured.__doc__ = f"doolkit 1.42's {name}: `dnekit.metrics.{family}.{name}` of the mesh."
    return measured


inclination = _doolkit("slope", "inclination")
angularity = _doolkit("slope", "angularity")
elevation = _doolkit("relief", "elevation")
hypsodonty = _doolkit("relief", "hypsodonty")
relief_rate = _doolkit("relief", "relief_rate")
gamma = _doolkit("relief", "gamma")
shape_indices = _doolkit("relief", "shape_indices")
elevation_profile = _doolkit("relief", "elevation_profile")


def check(path: str | os.PathLike) -> dict:
    """What a mesh file is before it is measured: `dnekit check`'s row (measurable, problem,
    pieces, boundary loops, non-manifold edges, ...). Never raises for a bad file: its row
    says why."""
    from .inspection.check import check_file

    return check_file(os.fspath(path))

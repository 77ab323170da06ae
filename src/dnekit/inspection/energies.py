"""The energy of every face, for maps of the mesh: ariaDNE's (the mean of the face's three
vertices' local energies, ariaDNE being defined on vertices) and DNE's (e × area, molaR's
defaults but for the boundary discard chosen), both on ariaDNE's cleaned mesh. The
boundary-face experiment and the study's energy render draw on it; `dnekit view` and
`dnekit map` show instead what each command counts on the mesh as the file gives it
(`dnekit.inspection.layers`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh.clean import CleanMesh, clean_mesh
from ..mesh.core import Mesh
from ..metrics.ariadne import AriadneResult, ariadne
from ..metrics.dne import DNEResult, dne, dne_options
from ..presets import check_choice

FRAMES = ("unit_area", "file")


@dataclass(frozen=True)
class FaceEnergies:
    """`clean` (the cleaned mesh the faces are of), ariaDNE's and DNE's results on it
    (`result`, `dne_result`), and per face of clean.faces its `ariadne` and `dne` energies."""

    clean: CleanMesh
    result: AriadneResult
    dne_result: DNEResult
    ariadne: np.ndarray
    dne: np.ndarray


def face_energies(
    mesh: Mesh,
    bandwidth: float,
    distance: str,
    workers: int = 1,
    boundary: str = "none",
    frame: str = "unit_area",
) -> FaceEnergies:
    """Both metrics' energy of every face of the cleaned mesh.

    DNE is computed in the cleaned mesh's unit-area frame (``frame="unit_area"``) or in the
    file's units (``"file"``, as `dnekit dne` would); its boundary discard is `boundary`
    (``none``: every face, to see what the boundary contributes; ``vertex``: molaR's).

    Examples
    --------
    >>> from dnekit.mesh.shapes import hemisphere
    >>> energies = face_energies(Mesh(*hemisphere(8, 16)), 0.08, "euclidean")
    >>> energies.ariadne.shape == energies.dne.shape == (energies.clean.faces.shape[0],)
    True
    """
    check_choice("frame", frame, FRAMES)
    clean = clean_mesh(mesh, warn_components=False)
    (result,) = ariadne(clean, bandwidth, distance, workers=workers)
    vertices = (
        clean.vertices if frame == "unit_area" else clean.vertices / clean.scale + clean.center
    )
    energy = dne(
        Mesh(vertices, clean.faces, path=mesh.path), dne_options("molar", boundary=boundary)
    )
    return FaceEnergies(
        clean,
        result,
        energy,
        result.local_energy[clean.faces].mean(axis=1),
        energy.energy * energy.area,
    )

"""Uniform noise on the vertices, seeded, in the mesh's unit-area frame or raw."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    unit_area_frame,
)
from ..presets import (
    NOISE_FRAMES,
    check_choice,
)


def add_uniform_noise(mesh: Mesh, amplitude: float, seed: int, frame: str = "unit_area") -> Mesh:
    """Add an independent U[-amplitude, amplitude] draw to x, y and z of every vertex.

    ``frame="unit_area"`` applies the noise where the mesh is centred at its vertex mean and
    scaled to total area 1 (the frame of ariaDNE's bandwidth) and maps the result back;
    ``frame="raw"`` uses the file's own units.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> noisy = add_uniform_noise(Mesh(*grid(4)), 0.01, seed=1, frame="raw")
    >>> bool(np.abs(noisy.vertices - grid(4)[0]).max() <= 0.01)
    True
    """
    check_choice("noise frame", frame, NOISE_FRAMES)
    if not (np.isfinite(amplitude) and amplitude >= 0):
        raise ParameterError(f"noise amplitude must be a finite number >= 0, got {amplitude}")
    noise = np.random.default_rng(seed).uniform(-amplitude, amplitude, mesh.vertices.shape)
    if frame == "raw":
        return Mesh(mesh.vertices + noise, mesh.faces.copy(), None, mesh.path)
    centre, scale = unit_area_frame(mesh.vertices, mesh.faces)
    unit = (mesh.vertices - centre) * scale + noise
    return Mesh(unit / scale + centre, mesh.faces.copy(), None, mesh.path)

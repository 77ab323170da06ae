"""Layer 3, prep: mesh preparation as morphologists do it, each step a pure function
mesh -> new mesh, deterministic for a given seed.

`decimate`, `smooth`, `add_uniform_noise` and `remesh` (the study's perturbations),
`hausdorff_distance` (how far a prepared surface moved), `molar_clean` and
`orient_coherently`, `repair`, the correspondence between two surfaces, and the published
preparation `protocols`. A sibling of `dnekit.metrics`: neither imports the other.

Examples
--------
>>> import dnekit
>>> from dnekit.mesh.shapes import hemisphere
>>> tooth = dnekit.Mesh(*hemisphere(12))
>>> dnekit.prep.decimate(tooth, 100, method="fast").n_faces <= 100
True
"""

from .cleanup import molar_clean, orient_coherently
from .decimation import decimate, preparation_method
from .hausdorff import HAUSDORFF_METHODS, SampledSurface, hausdorff_distance
from .meshlab import PrepError
from .noise import add_uniform_noise
from .protocols import PROTOCOLS, Protocol, Step, apply_protocol, protocol_named
from .remeshing import poisson_disk_samples, remesh
from .repair import repair
from .smoothing import cotangent_weights, smooth

__all__ = [
    "HAUSDORFF_METHODS",
    "PROTOCOLS",
    "PrepError",
    "Protocol",
    "SampledSurface",
    "Step",
    "add_uniform_noise",
    "apply_protocol",
    "cotangent_weights",
    "decimate",
    "hausdorff_distance",
    "molar_clean",
    "orient_coherently",
    "poisson_disk_samples",
    "preparation_method",
    "protocol_named",
    "remesh",
    "repair",
    "smooth",
]

"""Layer 2, mesh: the triangle mesh and what is true of it whatever is measured on it.

`Mesh` (`core`), reading and writing files (`formats`), edges and adjacency (`connectivity`,
`geometry`), topology, molaR's reading (`rvcg`), test shapes, cleaning, orientation and
vertex distances. Imports only numerics and the bottom layer.
"""

from .core import Mesh

__all__ = ["Mesh"]

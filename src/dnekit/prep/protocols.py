"""Published mesh-preparation protocols, each a registered, versioned sequence of dnekit's
preparation steps with its citation and every parameter.

Where a publication leaves a parameter open (which MeshLab filters "cleaning" means, how
many iterations of a smoothing), the step names that parameter in `ours`: the value is
dnekit's choice, said so wherever the protocol is listed. A protocol is applied to a mesh in
the file's units (`apply_protocol`); `dnekit prep protocol` and the study's
`prepare.protocol` use this registry, so a protocol added here appears in both.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ParameterError
from ..mesh.core import Mesh


def _ariadne_clean(mesh: Mesh, **_) -> Mesh:
    from ..mesh.clean import clean_mesh

    clean = clean_mesh(mesh, warn_components=False)
    # Back to the file's units: clean_mesh centres the mesh and scales it to unit area.
    return Mesh(clean.vertices / clean.scale + clean.center, clean.faces, path=mesh.path)


def _meshlab_clean(mesh: Mesh, **_) -> Mesh:
    from .repair import repair

    return repair(mesh)[0]


def _molar_clean(mesh: Mesh, **_) -> Mesh:
    from .cleanup import molar_clean

    return molar_clean(mesh)


def _decimate(mesh: Mesh, faces: int, method: str = "quadric") -> Mesh:
    from .decimation import decimate

    # A mesh already at or below the target is kept as it is, as every protocol means.
    return decimate(mesh, faces, method) if mesh.n_faces > faces else mesh


def _smooth(mesh: Mesh, method: str, iterations: int, step: float | None = None, mu=-0.53):
    from .smoothing import smooth

    return smooth(mesh, method, iterations, step, mu)


# What a step may do: the name in a protocol, and the function of (mesh, **parameters).
OPERATIONS: dict[str, Callable[..., Mesh]] = {
    "ariadne_clean": _ariadne_clean,
    "meshlab_clean": _meshlab_clean,
    "molar_clean": _molar_clean,
    "decimate": _decimate,
    "smooth": _smooth,
}


@dataclass(frozen=True)
class Step:
    """One step: an `OPERATIONS` name, its parameters, and which of them are dnekit's
    choice (the publication leaves them open)."""

    operation: str
    parameters: tuple[tuple[str, object], ...] = ()
    ours: tuple[str, ...] = ()

    def apply(self, mesh: Mesh) -> Mesh:
        return OPERATIONS[self.operation](mesh, **dict(self.parameters))

    def describe(self) -> str:
        """The step as one line: its operation and parameters, ours marked.

        Examples
        --------
        >>> step = Step("smooth", (("method", "taubin"), ("iterations", 10)), ours=("iterations",))
        >>> step.describe()
        'smooth method=taubin iterations=10 (ours: iterations)'
        """
        text = " ".join([self.operation, *(f"{k}={v}" for k, v in self.parameters)])
        return text + (f" (ours: {', '.join(self.ours)})" if self.ours else "")


@dataclass(frozen=True)
class Protocol:
    """A published preparation protocol: its name, version (of dnekit's reading of it), the
    publication, a summary, the steps in order, and what it prescribes for measuring that is
    not preparation (settings of the metrics, for the record)."""

    name: str
    version: str
    citation: str
    summary: str
    steps: tuple[Step, ...]
    measurement: str = ""


PROTOCOLS: dict[str, Protocol] = {}


def register(protocol: Protocol) -> Protocol:
    """Add a protocol to the registry (a test or a plugin can register one of its own)."""
    if protocol.name in PROTOCOLS:
        raise ValueError(f"protocol {protocol.name} is registered twice")
    for step in protocol.steps:
        if step.operation not in OPERATIONS:
            raise ValueError(f"protocol {protocol.name}: unknown operation {step.operation}")
    PROTOCOLS[protocol.name] = protocol
    return protocol


def unregister(name: str) -> None:
    PROTOCOLS.pop(name)


def protocol_named(name: str) -> Protocol:
    """The registered protocol of that name, or a ParameterError listing them."""
    if name not in PROTOCOLS:
        raise ParameterError(f"unknown protocol {name!r}; choose one of {', '.join(PROTOCOLS)}")
    return PROTOCOLS[name]


def apply_protocol(mesh: Mesh, name: str) -> tuple[Mesh, list[str]]:
    """The mesh prepared by the protocol's steps in order, and one line per step (the step
    and the faces it left)."""
    protocol = protocol_named(name)
    log = []
    for step in protocol.steps:
        mesh = step.apply(mesh)
        log.append(f"{step.describe()}: {mesh.n_faces} faces")
    return mesh, log


def listing() -> str:
    """Every registered protocol with its citation and steps, as `prep protocol --list`
    prints them."""
    blocks = []
    for protocol in PROTOCOLS.values():
        lines = [f"{protocol.name} (version {protocol.version}): {protocol.summary}"]
        lines.append(f"  {protocol.citation}")
        lines += [f"  {k}. {step.describe()}" for k, step in enumerate(protocol.steps, 1)]
        if protocol.measurement:
            lines.append(f"  measuring: {protocol.measurement}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


register(
    Protocol(
        "shan2019",
        "1",
        "Shan, Kovalsky, Winchester, Boyer & Daubechies (2019), Methods in Ecology and "
        "Evolution 10: 541-552, doi 10.1111/2041-210X.13148",
        "the ariaDNE paper's: its MATLAB code's cleaning, MeshLab's quadric decimation",
        (
            Step("ariadne_clean"),
            Step(
                "decimate",
                (("faces", 10_000), ("method", "quadric")),
                # The paper decimates to 20k..2k for its triangle-count test and names no
                # analysis resolution; 10,000 is the study's (prepare.analysis_faces).
                ours=("faces",),
            ),
        ),
        "ariaDNE at bandwidth 0.08; DNE as molaR's (0.1 % outliers, boundary faces out)",
    )
)
register(
    Protocol(
        "morphotester_1.1.1",
        "1",
        "Winchester (2016), PLoS ONE 11: e0147649 (MorphoTester); MorphoTester 1.1.1's "
        "documented settings",
        "MorphoTester's: 10,000 faces, 100 iterations of its implicit fairing",
        (
            Step(
                "decimate",
                (("faces", 10_000), ("method", "quadric")),
                # MorphoTester's users decimate before loading; which program does it is
                # not prescribed.
                ours=("method",),
            ),
            Step(
                "smooth",
                (("method", "implicit_fairing"), ("iterations", 100), ("step", 0.1)),
                ours=("step",),
            ),
        ),
        "DNE with outliers at 99.9 % of energy x area and the conditioning check on "
        "(dnekit dne --preset morphotester --outlier-by energy_area)",
    )
)
register(
    Protocol(
        "devries2024",
        "1",
        "de Vries et al. (2024): MeshLab cleaning, quadric decimation to 10,000 faces, HC "
        "Laplacian smoothing",
        "MeshLab's cleaning, its quadric decimation to 10,000 faces, HC Laplacian smoothing",
        (
            # "MeshLab cleaning" names no filters: those of dnekit prep repair (MeshLab's
            # duplicate, degenerate and unreferenced removals, non-manifold repair).
            Step("meshlab_clean", ours=("filters",)),
            Step("decimate", (("faces", 10_000), ("method", "quadric"))),
            Step(
                "smooth",
                (("method", "hc_laplacian"), ("iterations", 3)),
                # The number of passes is not given: 3, as the ariaDNE paper's HC smoothing.
                ours=("iterations",),
            ),
        ),
    )
)
register(
    Protocol(
        "morley_berthaume2023",
        "1",
        "Morley & Berthaume (2023): Taubin smoothing, 10 iterations, lambda 0.9, mu -0.95, "
        "then molaR's clean",
        "Taubin smoothing (10 iterations, lambda 0.9, mu -0.95), then molaR_Clean",
        (
            Step(
                "smooth",
                (("method", "taubin"), ("iterations", 10), ("step", 0.9), ("mu", -0.95)),
            ),
            Step("molar_clean"),
        ),
    )
)

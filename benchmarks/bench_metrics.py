"""Time DNE, RFI and OPCR on a 10,000-face molar against literal per-face loops.

    ./run python benchmarks/bench_metrics.py

The literal loops compute the same quantities one face at a time in plain Python (a 2 x 2
inverse per face for DNE; a breadth-first search over edge-adjacent faces per patch for
OPC), so the printed ratios show what the vectorized versions gain, and the values printed
beside them show that both give the same numbers.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np
import shapely

import dnekit
from dnekit.metrics.dne import dne, dne_vertex_normals
from dnekit.metrics.opc import opc, opc_bins, opcr
from dnekit.metrics.rfi import rfi

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data" / "meshes"


def best_of(function, repeats=5):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


def literal_energy_sum(mesh) -> float:
    """Sum of e * area over all faces, one face at a time (no exclusions)."""
    normals = dne_vertex_normals(mesh.vertices, mesh.faces, "sum")
    total = 0.0
    for face in mesh.faces:
        v, n = mesh.vertices[face], normals[face]
        b = np.array([v[1] - v[0], v[2] - v[0]])
        c = np.array([n[1] - n[0], n[2] - n[0]])
        g, h = b @ b.T, c @ c.T
        total += np.trace(np.linalg.inv(g) @ h) * 0.5 * np.sqrt(np.linalg.det(g))
    return total


def literal_opc(mesh, min_faces=3) -> int:
    """OPC at rotation 0 with molaR's bins, growing each patch face by face."""
    cross = np.cross(
        mesh.vertices[mesh.faces[:, 1]] - mesh.vertices[mesh.faces[:, 0]],
        mesh.vertices[mesh.faces[:, 2]] - mesh.vertices[mesh.faces[:, 0]],
    )
    bins = opc_bins(cross / np.linalg.norm(cross, axis=1, keepdims=True), "molar")
    by_edge = {}
    for index, (a, b, c) in enumerate(mesh.faces.tolist()):
        for edge in ((a, b), (b, c), (c, a)):
            by_edge.setdefault(tuple(sorted(edge)), []).append(index)
    neighbours = [[] for _ in range(len(mesh.faces))]
    for owners in by_edge.values():
        for f in owners:
            neighbours[f].extend(g for g in owners if g != f)
    seen, count = set(), 0
    for start in range(len(mesh.faces)):
        if start in seen:
            continue
        seen.add(start)
        queue, size = deque([start]), 0
        while queue:
            face = queue.popleft()
            size += 1
            for other in neighbours[face]:
                if other not in seen and bins[other] == bins[face]:
                    seen.add(other)
                    queue.append(other)
        count += size >= min_faces
    return count


def main() -> None:
    tooth = dnekit.load_mesh(MESHES / "molar_Tooth.ply", round_to_declared=True)
    print(f"molar_Tooth.ply: {tooth.n_faces:,} faces")

    seconds, result = best_of(lambda: dne(tooth, preset="molar"))
    print(f"DNE (molar preset): {seconds * 1000:.1f} ms (target <= 50 ms), DNE {result.dne:.4f}")
    no_exclusions = dnekit.metrics.dne.dne_options(
        "morphotester", boundary="none", condition="none", outlier_percent=0
    )
    fast, value = best_of(lambda: dne(tooth, no_exclusions).dne)
    slow, literal = best_of(lambda: literal_energy_sum(tooth), repeats=1)
    print(
        f"  vectorized energy sum {fast * 1000:.1f} ms vs literal per-face loop "
        f"{slow * 1000:.0f} ms ({slow / fast:.0f}x); values {value:.10f} / {literal:.10f}"
    )

    seconds, result = best_of(lambda: opcr(tooth, "molar"))
    print(
        f"OPCR, 8 rotations (molar preset): {seconds * 1000:.1f} ms (target <= 300 ms), "
        f"OPCR {result.opcr}"
    )
    adjacency = dnekit.metrics.opc.face_adjacency(tooth.faces)
    cross = np.cross(
        tooth.vertices[tooth.faces[:, 1]] - tooth.vertices[tooth.faces[:, 0]],
        tooth.vertices[tooth.faces[:, 2]] - tooth.vertices[tooth.faces[:, 0]],
    )
    bins = opc_bins(cross / np.linalg.norm(cross, axis=1, keepdims=True), "molar")
    fast, value = best_of(lambda: opc(bins, adjacency, 3))
    slow, literal = best_of(lambda: literal_opc(tooth), repeats=1)
    print(
        f"  one OPC {fast * 1000:.1f} ms vs literal breadth-first loop {slow * 1000:.0f} ms "
        f"({slow / fast:.0f}x); counts {value} / {literal}"
    )

    one, result = best_of(lambda: rfi(tooth))
    two, _ = best_of(lambda: rfi(tooth, workers=2))
    print(
        f"RFI (exact footprint): {one * 1000:.0f} ms in one thread, {two * 1000:.0f} ms in "
        f"two (target <= 300 ms), RFI {result.rfi:.5f}"
    )
    corners = tooth.vertices[tooth.faces][:, :, :2]
    single, area = best_of(lambda: shapely.union_all(shapely.polygons(corners)).area)
    print(
        f"  one union of every triangle: {single * 1000:.0f} ms; areas {result.area_2d!r} / "
        f"{area!r}"
    )


if __name__ == "__main__":
    main()

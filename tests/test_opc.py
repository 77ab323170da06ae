import numpy as np
import pytest

from conftest import conformance_rows, data_mesh
from dnekit import Mesh, MeshError, ParameterError, load_mesh
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics.opc import (
    edge_adjacent_face_pairs,
    face_adjacency,
    opc,
    opc_bins,
    opc_count,
    opcr,
)


def test_molar_values_for_tooth():
    # molaR vignette: OPC(Tooth) = 68, OPCr(Tooth) = 68.75, OPCr(Tooth, 5, 9, 2) = 79.4.
    tooth = load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)
    result = opcr(tooth, "molar")
    assert result.runs[0] == (0.0, 68)
    assert result.opcr == 68.75
    assert [degrees for degrees, _ in result.runs] == [i * 5.625 for i in range(8)]
    assert opcr(tooth, "molar", steps=5, step_degrees=9, min_faces=2).opcr == 79.4


MORPHOTESTER = conformance_rows("morphotester_expected_morphoresults.txt")


@pytest.mark.parametrize("row", MORPHOTESTER, ids=lambda r: r["Filename"])
def test_morphotester_opcr(row):
    result = opcr(load_mesh(data_mesh(row["Filename"])), "morphotester")
    assert result.opcr == float(row["OPCR"])


def test_bins_follow_each_programs_convention():
    angles = np.radians([0, 10, 30, 44, 46, 90, 179, -179, -90, -10])
    normals = np.column_stack([np.cos(angles), np.sin(angles), np.ones_like(angles)])
    # molaR: (-180, -135] is bin 0, ..., (135, 180] is bin 7.
    assert opc_bins(normals, "molar").tolist() == [3, 4, 4, 4, 5, 5, 7, 0, 1, 3]
    # MorphoTester: sectors centred on 0, 45, 90 ... degrees.
    assert opc_bins(normals, "morphotester").tolist() == [0, 0, 1, 1, 1, 2, 4, 4, 6, 0]


def test_patches_are_joined_through_edges_only():
    _, faces = grid(4)
    assert len(edge_adjacent_face_pairs(faces)) == 40  # 56 edges, 16 on the boundary
    assert opc(np.zeros(len(faces), dtype=np.int64), face_adjacency(faces), 1) == 1
    # Two faces of one bin meeting only at a corner are two patches of one face for
    # molaR, and no patch at all for MorphoTester (no same-bin neighbour).
    bowtie = np.array([[0, 1, 2], [0, 3, 4]])
    assert len(edge_adjacent_face_pairs(bowtie)) == 0
    assert opc(np.array([2, 2]), face_adjacency(bowtie), 1, "molar") == 2
    assert opc(np.array([2, 2]), face_adjacency(bowtie), 1, "morphotester") == 0


def test_sphere_patch_count_is_rotation_stable():
    result = opcr(Mesh(*icosphere(3)), "molar")
    counts = [count for _, count in result.runs]
    assert min(counts) >= 8 and max(counts) - min(counts) <= 8


def test_flat_mesh_and_bad_options_are_errors():
    with pytest.raises(MeshError, match="flat.ply: every face lies flat in XY"):
        opcr(Mesh(*grid(3), path="flat.ply"))
    with pytest.raises(
        ParameterError, match="unknown preset 'evans'; choose one of molar, morphotester"
    ):
        opcr(Mesh(*icosphere(1)), "evans")
    with pytest.raises(ParameterError, match="min_faces"):
        opcr(Mesh(*icosphere(1)), min_faces=0)


def test_molar_opc_at_one_orientation_with_its_bins_and_limits():
    # molaR 6.0's built vignette: OPC(Tooth) = 68, patches per bin 10 9 7 7 9 6 11 9;
    # OPC(Tooth, minimum_faces = 20) = 42; OPC(Tooth, minimum_area = 0.01) = 19.
    tooth = load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)
    result = opc_count(tooth, "molar")
    assert result.opc == 68 and result.per_bin == (10, 9, 7, 7, 9, 6, 11, 9)
    assert opc_count(tooth, "molar", min_faces=20).opc == 42
    assert opc_count(tooth, "molar", min_area=0.01).opc == 19
    # One orientation of OPCR's runs is the OPC turned by as much.
    runs = dict(opcr(tooth, "molar").runs)
    assert opc_count(tooth, "molar", rotation=11.25).opc == runs[11.25]


def test_doolkit_bins_are_compass_bearings_turned_by_the_rotation():
    # doolkit's orient(): bearing clockwise from +Y; bins [0, 45), [45, 90), ...
    bearings = np.array([0.0, 44.9, 45.0, 90.0, 200.0, 359.0])
    radians = np.radians(bearings)
    normals = np.column_stack([np.sin(radians), np.cos(radians), np.ones_like(radians)])
    assert opc_bins(normals, "doolkit").tolist() == [0, 0, 1, 2, 4, 7]
    # Turned by 10 degrees, the first bin is [10, 55) and the last wraps to [325, 10).
    assert opc_bins(normals, "doolkit", rotation=10).tolist() == [7, 0, 0, 1, 4, 7]
    # A face without a normal (zero area) is in no bin; a flat one has bearing 0.
    assert opc_bins(np.array([[np.nan] * 3, [0.0, 0.0, 1.0]]), "doolkit").tolist() == [-1, 0]


def test_doolkit_opc_of_tooth_and_invariance_to_translation():
    tooth = load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)
    result = opc_count(tooth, "doolkit")
    # doolkit's bins start where molaR's do (multiples of 45 degrees): the same patches.
    assert result.opc == 68 and sorted(result.per_bin) == sorted((10, 9, 7, 7, 9, 6, 11, 9))
    moved = Mesh(tooth.vertices + [4.0, -2.0, 9.0], tooth.faces)
    for preset in ("molar", "doolkit", "morphotester"):
        assert opc_count(moved, preset).opc == opc_count(tooth, preset).opc


def test_rotation_step_must_be_a_usable_angle():
    sphere = Mesh(*icosphere(1))
    for step in (0.0, -5.0, 1e308, float("nan")):
        with pytest.raises(ParameterError, match="rotation step"):
            opcr(sphere, step_degrees=step)
    with pytest.raises(ParameterError, match="min_area a fraction"):
        opc_count(sphere, min_area=2.0)

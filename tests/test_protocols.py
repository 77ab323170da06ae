"""Published preparation protocols: each equals its steps applied by hand."""

import numpy as np
import pytest

from conftest import data_mesh
from dnekit.errors import ParameterError
from dnekit.mesh.clean import clean_mesh
from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import load_mesh
from dnekit.prep import decimate, molar_clean, smooth
from dnekit.prep.protocols import PROTOCOLS, Protocol, Step, apply_protocol, register, unregister
from dnekit.prep.repair import repair


def tooth() -> Mesh:
    # 20,000 faces, so that the protocols' decimations to 10,000 act.
    return load_mesh(data_mesh("signdne_high.ply"))


def by_hand(name: str, mesh: Mesh) -> Mesh:
    """Each registered protocol's published steps, called one by one."""
    if name == "shan2019":
        clean = clean_mesh(mesh, warn_components=False)
        mesh = Mesh(clean.vertices / clean.scale + clean.center, clean.faces)
        return decimate(mesh, 10_000, "quadric")
    if name == "morphotester_1.1.1":
        return smooth(decimate(mesh, 10_000, "quadric"), "implicit_fairing", 100, 0.1)
    if name == "devries2024":
        return smooth(decimate(repair(mesh)[0], 10_000, "quadric"), "hc_laplacian", 3)
    if name == "morley_berthaume2023":
        return molar_clean(smooth(mesh, "taubin", 10, 0.9, -0.95))
    raise AssertionError(f"no hand version of {name}")


@pytest.mark.parametrize("name", sorted(PROTOCOLS))
def test_each_protocol_is_its_steps_by_hand(name):
    mesh = tooth()
    prepared, log = apply_protocol(mesh, name)
    expected = by_hand(name, mesh)
    assert np.array_equal(prepared.faces, expected.faces)
    assert np.array_equal(prepared.vertices, expected.vertices)
    assert len(log) == len(PROTOCOLS[name].steps)
    assert log[-1].endswith(f": {prepared.n_faces} faces")


def test_protocols_that_decimate_reach_their_face_count_and_others_keep_it():
    mesh = tooth()
    assert apply_protocol(mesh, "devries2024")[0].n_faces == 10_000
    assert apply_protocol(mesh, "morley_berthaume2023")[0].n_faces == mesh.n_faces
    # A mesh already below the target is not decimated.
    small = load_mesh(data_mesh("signdne_low.ply"))
    assert apply_protocol(small, "devries2024")[0].n_faces == small.n_faces


def test_molar_clean_drops_zero_area_faces_then_unused_vertices():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [5, 5, 5], [0, 2, 0]])
    faces = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 5]])  # two collinear triangles
    cleaned = molar_clean(Mesh(vertices, faces))
    assert cleaned.faces.tolist() == [[0, 1, 2]]
    assert cleaned.vertices.tolist() == vertices[:3].tolist()


def test_choices_left_open_are_marked_as_ours_in_the_listing(capsys):
    from dnekit.cli import main

    assert main(["prep", "protocol", "--list"]) == 0
    listing = capsys.readouterr().out
    for name, protocol in PROTOCOLS.items():
        assert name in listing and protocol.citation in listing
    assert "smooth method=hc_laplacian iterations=3 (ours: iterations)" in listing
    assert "smooth method=taubin iterations=10 step=0.9 mu=-0.95\n" in listing


def test_prep_protocol_command_writes_the_prepared_mesh(tmp_path, capsys):
    from dnekit.cli import main

    out = tmp_path / "prepared.ply"
    source = data_mesh("signdne_high.ply")
    assert main(["prep", "protocol", "devries2024", str(source), str(out)]) == 0
    written = load_mesh(out)
    expected = by_hand("devries2024", tooth())
    assert np.allclose(written.vertices, expected.vertices) and written.n_faces == 10_000
    assert "decimate faces=10000 method=quadric: 10000 faces" in capsys.readouterr().err
    assert main(["prep", "protocol", "nope", str(source), str(tmp_path / "x.ply")]) == 1
    assert "unknown protocol 'nope'; choose one of shan2019" in capsys.readouterr().err
    assert not (tmp_path / "x.ply").exists()
    assert main(["prep", "protocol", "devries2024"]) == 1
    assert "needs NAME IN OUT" in capsys.readouterr().err


def test_a_protocol_is_added_in_one_place():
    mine = Protocol(
        "mine",
        "1",
        "nobody (2026)",
        "one pass",
        (Step("smooth", (("method", "laplacian"), ("iterations", 1))),),
    )
    register(mine)
    try:
        prepared, _ = apply_protocol(tooth(), "mine")
        assert np.array_equal(prepared.vertices, smooth(tooth(), "laplacian", 1).vertices)
        with pytest.raises(ValueError, match="registered twice"):
            register(mine)
    finally:
        unregister("mine")
    with pytest.raises(ValueError, match="unknown operation"):
        register(Protocol("bad", "1", "", "", (Step("sculpt"),)))
    with pytest.raises(ParameterError, match="unknown protocol 'mine'"):
        apply_protocol(tooth(), "mine")

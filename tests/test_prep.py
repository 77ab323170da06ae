import numpy as np
import pytest

from conftest import conformance_rows, data_mesh
from dnekit import Mesh, ParameterError, load_mesh
from dnekit.cli import main
from dnekit.mesh.geometry import boundary_edges, edges
from dnekit.mesh.shapes import grid, icosphere
from dnekit.prep import PrepError, add_uniform_noise, decimate, hausdorff_distance, remesh, smooth
from dnekit.prep.meshlab import apply_filter, meshset_of


def edge_face_counts(faces):
    keys = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), 1)
    return np.unique(keys, axis=0, return_counts=True)[1]


@pytest.fixture(scope="module")
def tooth():
    return load_mesh(data_mesh("molar_Tooth.ply"))


@pytest.mark.parametrize("target", [8000, 4000, 2000])
def test_quadric_decimation_hits_the_count_and_keeps_the_surface_open(tooth, target):
    result = decimate(tooth, target)
    # An edge collapse removes two faces: from 9,999 faces the count ends one off target.
    assert abs(result.n_faces - target) <= max(1, 0.005 * target)
    assert len(boundary_edges(result.faces)) > 0
    assert edge_face_counts(result.faces).max() <= 2  # still manifold
    assert result.faces.max() < result.n_vertices


def test_quadric_decimation_is_exact_where_parity_allows():
    high = load_mesh(data_mesh("signdne_high.ply"))
    for target in (16000, 12000, 2000):
        assert decimate(high, target).n_faces == target


def test_fast_decimation_is_within_half_a_percent(tooth):
    for target in (6000, 2000):
        assert abs(decimate(tooth, target, "fast").n_faces - target) <= 0.005 * target


def test_staged_decimation_is_the_quadric_alone_below_the_intermediate_size(tooth):
    """A mesh not above factor x target faces goes straight to MeshLab's quadric: the same
    mesh, bit for bit."""
    staged = decimate(tooth, 2000, "staged", intermediate_factor=8)
    quadric = decimate(tooth, 2000, "quadric")
    np.testing.assert_array_equal(staged.vertices, quadric.vertices)
    np.testing.assert_array_equal(staged.faces, quadric.faces)


def test_staged_decimation_of_a_dense_surface_keeps_the_quadrics_surface_quality():
    """A 128,000-face surface (signdne_normal Loop-subdivided twice) to 2,000 faces through
    16,000 (fast-simplification, border kept) and then the quadric: the quadric's face
    count, an open manifold surface with the whole border kept as the quadric keeps it, no
    face turned against the dense surface, and as close to it (Hausdorff) as the quadric's
    result. Its metrics are not the quadric's to 1 % (docs/performance.md: no decimation
    path is; the quadric's own result moves by more under a 1e-5 noise)."""
    import pymeshlab
    from scipy.spatial import cKDTree

    from dnekit.mesh.geometry import face_normals

    meshes = pymeshlab.MeshSet()
    meshes.load_new_mesh(str(data_mesh("signdne_normal.ply")))
    meshes.meshing_surface_subdivision_loop(iterations=2, threshold=pymeshlab.PercentageValue(0))
    dense = Mesh(meshes.current_mesh().vertex_matrix(), meshes.current_mesh().face_matrix())
    staged = decimate(dense, 2000, "staged", intermediate_factor=8)
    quadric = decimate(dense, 2000, "quadric")
    assert staged.n_faces == quadric.n_faces == 2000
    assert edge_face_counts(staged.faces).max() <= 2
    assert len(boundary_edges(staged.faces)) == len(boundary_edges(dense.faces))
    tree = cKDTree(dense.vertices[dense.faces].mean(axis=1))
    _, nearest = tree.query(staged.vertices[staged.faces].mean(axis=1))
    agreement = (
        face_normals(staged.vertices, staged.faces)
        * face_normals(dense.vertices, dense.faces)[nearest]
    ).sum(axis=1)
    assert agreement.min() > 0.5
    assert hausdorff_distance(staged, dense) <= 1.25 * hausdorff_distance(quadric, dense)


def test_the_configuration_names_when_the_workflow_decimates_in_stages():
    from pathlib import Path

    import yaml

    from dnekit.study.settings import check_settings

    schema = Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml"
    config = yaml.safe_load((schema.parents[2] / "config" / "config.yaml").read_text())
    assert config["prepare"]["staged_above_faces"] is None  # the paper's quadric alone
    for value in (None, 500_000):
        config["prepare"]["staged_above_faces"] = value
        check_settings(config, schema, "config.yaml")
    config["prepare"]["staged_above_faces"] = 10
    with pytest.raises(ParameterError, match="staged_above_faces"):
        check_settings(config, schema, "config.yaml")


def test_decimation_rejects_bad_targets(tooth):
    with pytest.raises(ParameterError, match="molar_Tooth.ply: target of 9999 faces"):
        decimate(tooth, 9999)
    with pytest.raises(ParameterError, match="choose one of quadric, fast, staged"):
        decimate(tooth, 100, "clustering")
    with pytest.raises(ParameterError, match="intermediate factor must be above 1"):
        decimate(tooth, 100, "staged", intermediate_factor=1)


@pytest.mark.parametrize("method", ["isotropic", "poisson"])
def test_remeshing_gives_another_triangulation_of_the_same_surface(tooth, method):
    first, again, other = (remesh(tooth, seed, method) for seed in (1, 1, 2))
    np.testing.assert_array_equal(first.vertices, again.vertices)
    np.testing.assert_array_equal(first.faces, again.faces)
    assert first.n_vertices != other.n_vertices or not np.array_equal(
        first.vertices, other.vertices
    )
    diagonal = np.linalg.norm(np.ptp(tooth.vertices, axis=0))
    for result in (first, other):
        assert abs(result.n_faces - tooth.n_faces) <= 0.1 * tooth.n_faces
        assert hausdorff_distance(tooth, result) <= 0.01 * diagonal
        assert len(boundary_edges(result.faces)) > 0
        assert edge_face_counts(result.faces).max() <= 2


def test_hausdorff_distance_of_a_lifted_vertex_is_its_height():
    vertices, faces = grid(10)
    flat = Mesh(vertices, faces)
    lifted = vertices.copy()
    centre = int(np.argmin(np.linalg.norm(vertices[:, :2] - 0.5, axis=1)))
    lifted[centre, 2] = 0.037
    bump = Mesh(lifted, faces)
    for method in ("sampled", "meshlab"):
        assert hausdorff_distance(flat, bump, method) == pytest.approx(0.037, rel=1e-6)
        assert hausdorff_distance(bump, flat, method) == pytest.approx(0.037, rel=1e-6)
    assert hausdorff_distance(flat, flat) < 1e-15
    with pytest.raises(ParameterError, match="unknown Hausdorff method 'metro'; choose one of"):
        hausdorff_distance(flat, bump, "metro")


def farthest_at_a_face_centre():
    """A triangle and three small ones in its corners: the farthest of the triangle's
    samples from them is its centre (0.534; the points on its edges reach 0.45)."""
    corners = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    patches = [
        [c, c + 0.05 * (corners[(k + 1) % 3] - c), c + 0.05 * (corners[(k + 2) % 3] - c)]
        for k, c in enumerate(corners)
    ]
    return Mesh(corners, [[0, 1, 2]]), Mesh(
        np.reshape(patches, (-1, 3)), np.arange(9).reshape(3, 3)
    )


def farthest_on_an_edge():
    """A triangle over two small ones at its base's ends and one across its top: the farthest
    point is the base's midpoint, 0.12 from the top one (inside the face, less)."""
    a, b, c = [0.0, 0, 0], [1.0, 0, 0], [0.5, 0.3, 0]
    patches = [a, [0.05, 0, 0], [0.05, 0.015, 0], b, [0.95, 0.015, 0], [0.95, 0, 0]]
    patches += [[0.2, 0.12, 0], [0.8, 0.12, 0], c]
    return Mesh([a, b, c], [[0, 1, 2]]), Mesh(patches, np.arange(9).reshape(3, 3))


def test_meshlabs_hausdorff_distance_samples_faces_and_edges():
    # Vertices alone would give 0.45 and 0.11: MeshLab's samples on the face and on the
    # edges reach further (its random face samples not the centre itself).
    triangle, corners = farthest_at_a_face_centre()
    assert 0.47 < hausdorff_distance(triangle, corners, "meshlab") < 0.534049
    triangle, top = farthest_on_an_edge()
    assert hausdorff_distance(triangle, top, "meshlab") == pytest.approx(0.12, abs=1e-7)


def test_sampled_hausdorff_distance_agrees_with_meshlabs(tooth):
    # A coarser mesh of a real molar: the largest distance is where it cuts the cusps.
    coarse = decimate(tooth, 1000)
    sampled = hausdorff_distance(tooth, coarse)
    assert sampled > 0
    assert sampled == pytest.approx(hausdorff_distance(tooth, coarse, "meshlab"), rel=1e-3)


def every_faces_lattice(mesh, order):
    # Every face's barycentric lattice, shared points repeated (the reference).
    steps = [(i, j, order - i - j) for i in range(order + 1) for j in range(order + 1 - i)]
    lattice = np.array(steps, dtype=np.float64) / order
    return np.einsum("lk,fkd->fld", lattice, mesh.vertices[mesh.faces]).reshape(-1, 3)


@pytest.mark.parametrize("order", [2, 3, 4])
def test_hausdorff_samples_on_faces_are_each_faces_own_lattice_points(tooth, order):
    from dnekit.prep.hausdorff import _lattice_points

    every = every_faces_lattice(tooth, order).reshape(tooth.n_faces, -1, 3)
    steps = [(i, j, order - i - j) for i in range(order + 1) for j in range(order + 1 - i)]
    not_corner = [k for k, step in enumerate(steps) if max(step) < order]
    some = np.array([0, 7, 7, tooth.n_faces - 1])  # any faces, in any order, bit for bit
    assert np.array_equal(
        _lattice_points(tooth, np.arange(tooth.n_faces), order), every[:, not_corner]
    )
    assert np.array_equal(_lattice_points(tooth, some, order), every[some][:, not_corner])


def largest_distance_of_every_sample(first, second):
    """The sampled Hausdorff distance by definition: every lattice point of order 3 of every
    face (corners included, shared points repeated) asked of libigl's tree, both ways."""
    import igl

    def largest(points_of, surface):
        tree = igl.AABB()
        vertices = np.ascontiguousarray(surface.vertices, dtype=np.float64)
        faces = np.ascontiguousarray(surface.faces, dtype=np.int64)
        tree.init(vertices, faces)
        points = np.ascontiguousarray(every_faces_lattice(points_of, 3))
        return tree.squared_distance(vertices, faces, points)[0].max()

    return float(np.sqrt(max(largest(first, second), largest(second, first))))


def dust_around(mesh, bare):
    """Tiny disjoint triangles (0.001 across) at every lattice point of order 3 of the mesh
    but `bare`: the farthest of the mesh's samples from them is `bare`, and the walks of the
    bounds, which cannot cross between triangles, give every other sample a loose bound."""
    points = np.unique(np.round(every_faces_lattice(mesh, 3), 12), axis=0)
    points = points[np.linalg.norm(points - bare, axis=1) > 1e-9]
    corners = np.stack([points, points + [1e-3, 0, 0], points + [0, 1e-3, 0]], axis=1)
    return Mesh(corners.reshape(-1, 3), np.arange(3 * len(points)).reshape(-1, 3))


def dust_cases():
    triangle = Mesh([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    sheet = Mesh(*grid(20))
    return {
        # The first of face 0's own lattice points (on the triangle's edge, no other's).
        "the first lattice point of face 0 bare": (
            triangle,
            dust_around(triangle, every_faces_lattice(triangle, 3)[1]),
        ),
        # A point on an edge, thousands of loose bounds above its distance.
        "an edge point among loose bounds": (
            sheet,
            dust_around(sheet, every_faces_lattice(sheet, 3).reshape(-1, 10, 3)[400, 1]),
        ),
    }


def hausdorff_cases(tooth):
    coarse = decimate(tooth, 1000)
    colobus = load_mesh(data_mesh("Colobus_guereza_1938-9-9-4.ply"))
    vertices, faces = tooth.vertices, tooth.faces
    twice = Mesh(
        np.vstack([vertices, vertices + [3.0, 0, 0]]), np.vstack([faces, faces + len(vertices)])
    )
    # A degenerate face (three corners on a line) and a vertex no face uses.
    squashed = vertices.copy()
    a, b, c = faces[5]
    squashed[c] = 0.5 * (squashed[a] + squashed[b])
    odd = Mesh(np.vstack([squashed, [[50.0, 50.0, 50.0]]]), faces)
    far = Mesh(vertices + 1e4, faces)
    return {
        "coarser": (tooth, coarse),
        # Loose bounds: hundreds of samples reach the largest distance before it is found
        # (asking only the first of them misses it by 14 % here).
        "decimated to 100 faces": (colobus, decimate(colobus, 100)),
        "re-meshed": (tooth, remesh(tooth, 3, "isotropic")),
        "noisy": (tooth, add_uniform_noise(tooth, 0.02, seed=4)),
        "moved apart": (tooth, Mesh(vertices + [0.0, 0.0, 5.0], faces)),
        "two components": (twice, coarse),
        "degenerate face, stray vertex": (odd, coarse),
        "far from the origin": (
            far,
            Mesh(decimate(tooth, 2000).vertices + 1e4, decimate(tooth, 2000).faces),
        ),
        "itself": (tooth, tooth),
        "farthest at a face's centre": farthest_at_a_face_centre(),
        "farthest on an edge": farthest_on_an_edge(),
        **dust_cases(),
    }


def test_the_sampled_hausdorff_distance_is_every_samples_largest_exact_distance(tooth):
    # The bounds only decide which samples are asked: the answer is the definition's, bit
    # for bit, whatever the meshes.
    for name, (first, second) in hausdorff_cases(tooth).items():
        expected = largest_distance_of_every_sample(first, second)
        assert hausdorff_distance(first, second) == expected, name
        assert hausdorff_distance(second, first) == expected, name
    assert largest_distance_of_every_sample(*farthest_at_a_face_centre()) == pytest.approx(
        np.sqrt(1 / 3) - 0.05 * np.sqrt(0.75), rel=1e-12
    )
    # The bare points' distances to the nearest of the dust: a third of a side, less 0.001.
    bare = dust_cases()
    assert hausdorff_distance(*bare["the first lattice point of face 0 bare"]) == pytest.approx(
        1 / 3 - 1e-3, rel=1e-12
    )
    assert hausdorff_distance(*bare["an edge point among loose bounds"]) == pytest.approx(
        0.05 / 3 - 1e-3, rel=1e-9
    )


def test_meshlabs_hausdorff_distance_is_asked_for_every_kind_of_sample(monkeypatch):
    # What MeshLab's filter is given: vertices, edges and faces sampled, ten samples a face
    # of the larger mesh, and no distance cut off (as far apart as the meshes are).
    import pymeshlab

    asked = []
    original = pymeshlab.MeshSet.apply_filter

    def spy(self, name, **options):
        asked.append((name, options))
        return original(self, name, **options)

    monkeypatch.setattr(pymeshlab.MeshSet, "apply_filter", spy)
    vertices, faces = grid(6)
    flat, far = Mesh(vertices, faces), Mesh(vertices + [0, 0, 3.0], faces)
    assert hausdorff_distance(flat, far, "meshlab") == pytest.approx(3.0, rel=1e-6)
    calls = [options for name, options in asked if name == "get_hausdorff_distance"]
    assert [(c["sampledmesh"], c["targetmesh"]) for c in calls] == [(0, 1), (1, 0)]
    for options in calls:
        assert options["samplevert"] and options["sampleedge"] and options["sampleface"]
        assert options["samplenum"] == 10 * flat.n_faces
        assert options["maxdist"].value() == 100


def test_a_walks_bound_is_never_below_the_exact_distance_to_its_triangle():
    import igl

    from dnekit.kernels.nearest import _to_triangle, triangle_frames

    rng = np.random.default_rng(11)
    triangles = rng.normal(size=(400, 3, 3))
    triangles[:40, 2] = 0.5 * (triangles[:40, 0] + triangles[:40, 1])  # on a line
    triangles[40:60, 1] = triangles[40:60, 0]  # two corners the same
    triangles[60:70] = triangles[60:70, :1]  # a point
    vertices = triangles.reshape(-1, 3)
    faces = np.arange(len(vertices)).reshape(-1, 3)
    frames = triangle_frames(vertices, faces)
    inside = 0
    for t in range(len(faces)):
        points = triangles[t].mean(axis=0) + rng.normal(size=(20, 3)) * rng.choice([0.01, 1, 10])
        exact = igl.point_mesh_squared_distance(points, triangles[t], np.array([[0, 1, 2]]))[0]
        bound = np.array([_to_triangle(*p, frames, t) for p in points])
        assert np.all(bound >= exact * (1 - 1e-12) - 1e-12), t
        # Where the projection falls inside a proper triangle the bound is the distance.
        normal = np.cross(triangles[t, 1] - triangles[t, 0], triangles[t, 2] - triangles[t, 0])
        if np.linalg.norm(normal) > 1e-3:
            projected = points - np.outer((points - triangles[t, 0]) @ normal, normal) / (
                normal @ normal
            )
            weights = igl.barycentric_coordinates(
                projected,
                *(np.repeat(triangles[t, k][None], len(points), axis=0) for k in range(3)),
            )
            within = (weights > 1e-9).all(axis=1)
            inside += within.sum()
            np.testing.assert_allclose(bound[within], exact[within], rtol=1e-9, atol=1e-12)
    assert inside > 100


def test_a_sampled_surface_reused_gives_the_same_distance(tooth):
    from dnekit.prep import SampledSurface

    coarse = decimate(tooth, 1000)
    surface = SampledSurface(tooth)
    expected = hausdorff_distance(tooth, coarse)
    assert hausdorff_distance(surface, coarse) == expected
    assert hausdorff_distance(coarse, surface) == expected
    assert hausdorff_distance(surface, SampledSurface(coarse), "meshlab") == hausdorff_distance(
        tooth, coarse, "meshlab"
    )


def test_noise_is_uniform_bounded_and_seeded():
    vertices, faces = grid(60)
    mesh = Mesh(vertices, faces)
    noisy = add_uniform_noise(mesh, 0.01, seed=7, frame="raw")
    delta = noisy.vertices - vertices
    assert np.abs(delta).max() <= 0.01
    assert np.abs(delta.mean(axis=0)).max() < 0.0005
    assert np.abs(np.corrcoef(delta.T) - np.eye(3)).max() < 0.05
    assert delta.std(axis=0) == pytest.approx([0.01 / np.sqrt(3)] * 3, rel=0.05)
    np.testing.assert_array_equal(add_uniform_noise(mesh, 0.01, 7, "raw").vertices, noisy.vertices)
    assert not np.array_equal(add_uniform_noise(mesh, 0.01, 8, "raw").vertices, noisy.vertices)


def test_unit_area_noise_is_scaled_back_to_file_units():
    vertices, faces = grid(40, size=10.0)  # area 100: one unit-area unit is 10 file units
    noisy = add_uniform_noise(Mesh(vertices, faces), 0.003, seed=1, frame="unit_area")
    delta = noisy.vertices - vertices
    assert np.abs(delta).max() <= 0.03 + 1e-12
    assert np.abs(delta).max() > 0.025
    for amplitude in (-1, np.inf, np.nan):
        with pytest.raises(ParameterError, match="must be a finite number >= 0"):
            add_uniform_noise(Mesh(vertices, faces), amplitude, seed=1)


def roughness(mesh):
    """Spread of the distance to the centre (zero for a perfect sphere)."""
    return np.linalg.norm(mesh.vertices, axis=1).std()


@pytest.mark.parametrize(
    "method",
    [
        "hc_laplacian",
        "laplacian",
        "laplacian_free_boundary",
        "cotangent_laplacian",
        "taubin",
        "implicit_fairing",
        "implicit_fairing_normalized",
    ],
)
def test_smoothing_reduces_roughness_and_keeps_a_plane_flat(method):
    vertices, faces = icosphere(4)
    noisy = add_uniform_noise(Mesh(vertices, faces), 0.02, seed=3, frame="raw")
    assert roughness(smooth(noisy, method, 3)) < 0.85 * roughness(noisy)
    plane_vertices, plane_faces = grid(10)
    plane_vertices[:, :2] += np.random.default_rng(0).uniform(-0.02, 0.02, (121, 2))
    flat = smooth(Mesh(plane_vertices, plane_faces), method, 5)
    assert np.abs(flat.vertices[:, 2]).max() < 1e-12


def test_implicit_fairing_of_a_raised_hexagon_centre():
    # A regular hexagon with its centre raised by h and its rim fixed: by symmetry the
    # normalized cotangent weights are equal, so one step solves (1 + s) z = h.
    angles = np.radians(np.arange(0, 360, 60))
    vertices = np.vstack(
        [[0, 0, 0.3], np.column_stack([np.cos(angles), np.sin(angles), np.zeros(6)])]
    )
    faces = np.array([[0, 1 + k, 1 + (k + 1) % 6] for k in range(6)])
    result = smooth(Mesh(vertices, faces), "implicit_fairing_normalized", iterations=1, step=0.1)
    np.testing.assert_allclose(result.vertices[0], [0, 0, 0.3 / 1.1], atol=1e-15)
    np.testing.assert_array_equal(result.vertices[1:], vertices[1:])


def test_implicit_fairing_reproduces_morphotesters_own_unit_test():
    rows = conformance_rows("morphotester_implicit_fairing.tsv")

    def table(kind):
        return np.array(
            [[float(r["a"]), float(r["b"]), float(r["c"])] for r in rows if r["kind"] == kind]
        )

    vertices, faces, expected = table("vertex"), table("face").astype(np.int64), table("expected")
    result = smooth(Mesh(vertices, faces), "implicit_fairing", iterations=3, step=0.1)
    np.testing.assert_allclose(result.vertices, expected, rtol=0, atol=1e-8)
    # The earlier, normalized variant is a different operator: far from MorphoTester's.
    other = smooth(Mesh(vertices, faces), "implicit_fairing_normalized", 3, 0.1)
    assert np.abs(other.vertices - expected).max() > 0.1


def test_uniform_laplacian_holds_or_frees_the_boundary():
    vertices, faces = grid(6)
    vertices[:, 2] = np.random.default_rng(2).uniform(-0.05, 0.05, len(vertices))
    rim = np.unique(boundary_edges(faces))
    held = smooth(Mesh(vertices, faces), "laplacian", 5)
    free = smooth(Mesh(vertices, faces), "laplacian_free_boundary", 5)
    np.testing.assert_array_equal(held.vertices[rim], vertices[rim])
    assert np.abs(free.vertices[rim] - vertices[rim]).max() > 1e-3


def test_bad_steps_and_divergence_are_errors_not_meshes():
    mesh = Mesh(*icosphere(2), path="ball.ply")
    for step in (float("nan"), float("inf"), 0.0, -1.0):
        with pytest.raises(ParameterError, match="step must be a positive number"):
            smooth(mesh, "laplacian", 3, step=step)
    with pytest.raises(PrepError, match="ball.ply: Laplacian smoothing diverged"):
        smooth(mesh, "laplacian", 50, step=5)


def test_bad_smoothing_options():
    mesh = Mesh(*icosphere(1))
    with pytest.raises(ParameterError, match="hc_laplacian, laplacian, .*implicit_fairing"):
        smooth(mesh, "bilateral")
    with pytest.raises(ParameterError, match="iterations must not be negative"):
        smooth(mesh, "taubin", -1)


def test_a_failing_filter_names_filter_mesh_and_message():
    mesh = Mesh(*icosphere(1), path="ball.ply")
    with pytest.raises(
        PrepError,
        match="ball.ply: MeshLab filter meshing_decimation_quadric_"
        "edge_collapse failed: .*nosuchparameter",
    ):
        apply_filter(
            meshset_of(mesh), mesh, "meshing_decimation_quadric_edge_collapse", nosuchparameter=1
        )


def test_prep_command_takes_the_staged_intermediate_factor(tmp_path, capsys):
    source = str(data_mesh("molar_Tooth.ply"))
    staged = [
        [
            "prep",
            "decimate",
            source,
            str(tmp_path / f"{f}.ply"),
            "--faces",
            "1000",
            "--method",
            "staged",
            "--intermediate-factor",
            f,
        ]
        for f in ("2", "20")
    ]
    assert main(staged[0]) == 0 and main(staged[1]) == 0
    # x20 of 1,000 is above the tooth's 10,000 faces: the quadric alone, as the library says.
    quadric = decimate(load_mesh(source), 1000, "quadric")
    np.testing.assert_array_equal(load_mesh(tmp_path / "20.ply").faces, quadric.faces)
    assert not np.array_equal(load_mesh(tmp_path / "2.ply").vertices, quadric.vertices)
    out = tmp_path / "q.ply"
    command = [
        "prep",
        "decimate",
        source,
        str(out),
        "--faces",
        "1000",
        "--intermediate-factor",
        "4",
    ]
    assert main(command) == 1 and not out.exists()
    assert "applies to --method staged only" in capsys.readouterr().err


def test_prep_command_writes_binary_ply_and_never_overwrites(tmp_path):
    source = str(data_mesh("signdne_low.ply"))
    out = tmp_path / "small.ply"
    assert main(["prep", "decimate", source, str(out), "--faces", "1000"]) == 0
    assert out.read_bytes().startswith(b"ply\nformat binary_little_endian")
    assert abs(load_mesh(out).n_faces - 1000) <= 1
    assert (
        main(
            [
                "prep",
                "noise",
                str(out),
                str(tmp_path / "n.ply"),
                "--amplitude",
                "0.001",
                "--seed",
                "4",
            ]
        )
        == 0
    )
    assert main(["prep", "smooth", str(out), str(out)]) == 1
    assert len(edges(load_mesh(out).faces)) > 0

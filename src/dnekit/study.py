"""The experiments of the ariaDNE robustness study, and the tables built from them.

Each experiment takes one specimen's mesh and returns long-format rows (one per mesh
variant, metric and bandwidth): the workflow runs one job per specimen and experiment and
concatenates the rows into results/metrics.csv. Every random draw is seeded from the
configuration's seed, the specimen id and the replicate number (`replicate_seed`).
"""

from __future__ import annotations

import hashlib
import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from .ariadne import ariadne
from .clean import clean_mesh
from .dne import dne, dne_options
from .errors import ParameterError
from .geometry import boundary_edges, boundary_vertices
from .mesh import Mesh
from .metrics import METRICS, label_order, study_values
from .prep import add_uniform_noise, decimate, hausdorff_distance, remesh, smooth
from .presets import check_choice

METRIC_COLUMNS = ("specimen_id", "experiment", "variant", "replicate", "metric", "bandwidth",
                  "value")
DIET_ABBREVIATIONS = {"folivore": "Fo", "frugivore": "Fr", "hard-object": "H",
                      "insectivore": "I"}


def replicate_seed(seed: int, specimen_id: str, replicate: int) -> int:
    """A seed that depends only on the configuration's seed, the specimen and the replicate
    (stable across runs and machines, unlike Python's hash()).

    Examples
    --------
    >>> replicate_seed(1, "a", 2) == replicate_seed(1, "a", 2) != replicate_seed(1, "a", 3)
    True
    """
    digest = hashlib.sha256(f"{seed}/{specimen_id}/{replicate}".encode()).digest()
    return int.from_bytes(digest[:8], "little")


ORIENTATIONS = ("cervix", "none")


def upright(mesh: Mesh, orient: str) -> Mesh:
    """The crown as the orientation-dependent metrics measure it: turned by its cervical
    margin (``cervix``, `dnekit.orient`) or as it lies (``none``)."""
    from .orient import cervix_orientation

    check_choice("orient", orient, ORIENTATIONS)
    return cervix_orientation(mesh).apply(mesh) if orient == "cervix" else mesh


def measure(mesh: Mesh, bandwidths: Sequence[float], distance: str,
            workers: int = 1, orient: str = "cervix") -> list[tuple[str, float, float]]:
    """(metric, bandwidth, value) of every metric of the registry (`dnekit.metrics`) with
    its default preset: ariaDNE at each bandwidth, the others with no bandwidth (NaN), the
    orientation-dependent ones on the crown turned `upright`.

    A closed surface has no cervical margin to turn it by and no occlusal footprint: its
    orientation-dependent metrics are left out, with a warning.
    """
    oriented = None
    if len(boundary_edges(mesh.faces)):
        oriented = upright(mesh, orient)
    else:
        left_out = [name for name, metric in METRICS.items() if metric.needs_orientation]
        warnings.warn(f"{mesh.name}: a closed surface has no cervical margin or occlusal "
                      f"footprint; {', '.join(left_out)} are left out", stacklevel=2)
    return study_values(mesh, oriented, bandwidths, distance=distance, workers=workers)


def variant_rows(specimen_id, experiment, variant, replicate, measured) -> list[dict]:
    """Long-format rows for one measured mesh variant."""
    return [{"specimen_id": specimen_id, "experiment": experiment, "variant": variant,
             "replicate": replicate, "metric": metric, "bandwidth": bandwidth, "value": value}
            for metric, bandwidth, value in measured]


def triangle_count(mesh: Mesh, specimen_id: str, levels: Sequence[int],
                   bandwidths: Sequence[float], distance: str, workers: int = 1,
                   orient: str = "cervix") -> list[dict]:
    """Decimate to each face count (from the full mesh each time) and measure.

    Levels above the mesh's own face count are left out with a warning (a decimation
    cannot add faces, and measuring the same mesh under several levels would shrink the
    CV); fewer than two levels left is an error.
    """
    usable = [level for level in levels if level <= mesh.n_faces]
    if len(usable) < 2:
        raise ParameterError(
            f"specimen {specimen_id} has {mesh.n_faces} faces: the triangle-count levels "
            f"{list(levels)} leave fewer than two at or below that")
    if len(usable) < len(levels):
        warnings.warn(f"specimen {specimen_id} has {mesh.n_faces} faces: triangle-count levels "
                      f"{[level for level in levels if level > mesh.n_faces]} left out",
                      stacklevel=2)
    rows = []
    for level in usable:
        variant = mesh if level == mesh.n_faces else decimate(mesh, level)
        rows += variant_rows(specimen_id, "triangle_count", f"{level}_faces", 0,
                      measure(variant, bandwidths, distance, workers=workers, orient=orient))
    return rows


def remeshing(mesh: Mesh, specimen_id: str, replicates: int, seed: int, method: str,
              bandwidths: Sequence[float], distance: str, workers: int = 1,
              orient: str = "cervix") -> list[dict]:
    """Measure `replicates` seeded re-meshings of the same surface (`isotropic` or
    `poisson`; see `correspondence_remeshing` for the paper's method)."""
    rows = []
    for replicate in range(replicates):
        variant = remesh(mesh, replicate_seed(seed, specimen_id, replicate), method)
        rows += variant_rows(specimen_id, "remeshing", method, replicate,
                      measure(variant, bandwidths, distance, workers=workers, orient=orient))
    return rows


TRANSFER_COLUMNS = ("specimen_id", "donor_id", "n_vertices", "n_faces", "angle_degrees",
                    "reflected", "misfit", "hausdorff_over_diagonal", "n_folded_faces",
                    "n_snapped_vertices")


def correspondence_remeshing(mesh: Mesh, specimen_id: str, donors: dict[str, Mesh],
                             bandwidths: Sequence[float], distance: str,
                             workers: int = 1, orient: str = "cervix"
                             ) -> tuple[list[dict], pd.DataFrame]:
    """The paper's re-meshing: the specimen's own mesh (variant ``self``) and one mesh per
    donor, the donor's triangles carried onto this specimen's surface.

    Returns the metric rows and one row per donor describing the transfer (turn, mirror,
    misfit, symmetric Hausdorff distance over the bounding-box diagonal, folded faces).
    """
    from .correspondence import crown_map, transfer

    target = crown_map(mesh, "target")      # its map and point location, once for all donors
    rows = variant_rows(specimen_id, "remeshing", "self", 0,
                        measure(mesh, bandwidths, distance, workers=workers, orient=orient))
    diagonal = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    transfers = []
    for replicate, donor_id in enumerate(sorted(donors), start=1):
        moved = transfer(donors[donor_id], target)
        rows += variant_rows(specimen_id, "remeshing", donor_id, replicate,
                             measure(moved.mesh, bandwidths, distance, workers=workers,
                                     orient=orient))
        transfers.append({
            "specimen_id": specimen_id, "donor_id": donor_id,
            "n_vertices": moved.mesh.n_vertices, "n_faces": moved.mesh.n_faces,
            "angle_degrees": moved.angle_degrees, "reflected": moved.reflected,
            "misfit": moved.misfit,
            "hausdorff_over_diagonal": hausdorff_distance(mesh, moved.mesh) / diagonal,
            "n_folded_faces": moved.n_folded_faces,
            "n_snapped_vertices": moved.n_snapped_vertices})
    return rows, pd.DataFrame(transfers, columns=TRANSFER_COLUMNS)


def noise(mesh: Mesh, specimen_id: str, replicates: int, seed: int, amplitude: float,
          frame: str, bandwidths: Sequence[float], distance: str, workers: int = 1,
          orient: str = "cervix") -> list[dict]:
    """Measure `replicates` copies with seeded uniform noise."""
    rows = []
    for replicate in range(replicates):
        variant = add_uniform_noise(mesh, amplitude, replicate_seed(seed, specimen_id, replicate),
                                    frame)
        rows += variant_rows(specimen_id, "noise", f"uniform_{amplitude:g}_{frame}", replicate,
                      measure(variant, bandwidths, distance, workers=workers, orient=orient))
    return rows


def smoothed(mesh: Mesh, protocol: dict) -> Mesh:
    """The mesh smoothed by a protocol {method, iterations, and optionally step and mu}."""
    return smooth(mesh, protocol["method"], protocol["iterations"], protocol.get("step"),
                  protocol.get("mu", -0.53))


def smoothing(mesh: Mesh, specimen_id: str, protocols: dict, bandwidth: float, distance: str,
              workers: int = 1, orient: str = "cervix") -> list[dict]:
    """The raw mesh and one smoothed copy per protocol {name: {method, iterations, ...}}."""
    rows = variant_rows(specimen_id, "smoothing", "raw", 0,
                 measure(mesh, [bandwidth], distance, workers=workers, orient=orient))
    for name, protocol in protocols.items():
        rows += variant_rows(specimen_id, "smoothing", name, 0,
                      measure(smoothed(mesh, protocol), [bandwidth], distance,
                              workers=workers, orient=orient))
    return rows


def smoothing_series(mesh: Mesh, specimen_id: str, protocol: dict, iterations: Sequence[int],
                     bandwidth: float, distance: str, workers: int = 1,
                     orient: str = "cervix") -> list[dict]:
    """The raw mesh and one copy smoothed for each iteration count (from the raw mesh), by
    a protocol {method, and optionally step and mu}."""
    rows = variant_rows(specimen_id, "smoothing_series", "0", 0,
                        measure(mesh, [bandwidth], distance, workers=workers, orient=orient))
    for count in iterations:
        rows += variant_rows(specimen_id, "smoothing_series", str(count), 0,
                             measure(smoothed(mesh, {**protocol, "iterations": count}),
                                     [bandwidth], distance, workers=workers, orient=orient))
    return rows


def boundary_energy(mesh: Mesh, specimen_id: str, bandwidth: float, distance: str,
                    workers: int = 1) -> pd.DataFrame:
    """Relative energy of every face that touches the boundary, for ariaDNE and DNE.

    A face's ariaDNE energy is the mean of its three vertices' local energies (ariaDNE is
    defined on vertices); its DNE energy is e * area with boundary discard `none` (molaR
    defaults otherwise). Each is divided by the mean over all faces of the cleaned mesh.
    """
    clean = clean_mesh(mesh, warn_components=False)
    (result,) = ariadne(clean, bandwidth, distance, workers=workers)
    aria = result.local_energy[clean.faces].mean(axis=1)
    cleaned = Mesh(clean.vertices, clean.faces)
    energy = dne(cleaned, dne_options("molar", boundary="none"))
    dne_face = energy.energy * energy.area
    touching = boundary_vertices(clean.faces, clean.n_vertices)[clean.faces].any(axis=1)
    faces = np.flatnonzero(touching)
    return pd.DataFrame({
        "specimen_id": specimen_id, "face": np.tile(faces, 2),
        "metric": np.repeat(["ariadne", "dne"], len(faces)),
        "relative_energy": np.r_[aria[faces] / aria.mean(), dne_face[faces] / dne_face.mean()]})


def diet(mesh: Mesh, specimen_id: str, bandwidths: Sequence[float], distance: str,
         workers: int = 1, orient: str = "cervix") -> list[dict]:
    """Every metric of the prepared specimen (`measure`): ariaDNE at every bandwidth, the
    orientation-dependent metrics on the crown turned by its cervical margin
    (`orient="cervix"`) or as it lies (``none``)."""
    return variant_rows(specimen_id, "diet", "prepared", 0,
                        measure(mesh, bandwidths, distance, workers=workers, orient=orient))


def eps_profile(mesh: Mesh, specimen_id: str, bandwidths: Sequence[float], distance: str,
                workers: int = 1) -> list[dict]:
    """ariaDNE of the prepared specimen at every bandwidth of the profile, one pass."""
    return variant_rows(specimen_id, "eps_profile", "prepared", 0,
                        [("ariadne", r.bandwidth, r.total)
                         for r in ariadne(mesh, bandwidths, distance, workers=workers)])


# A vertex of the sin-surface with ariaDNE curvature above this is one that a hull sliver
# tilted (the surface's own curvature stays below 0.01 at the study's bandwidths).
SLIVER_CURVATURE = 0.1
AFFECTED_COLUMNS = ("specimen_id", "experiment", "replicate", "bandwidth", "max_curvature",
                    "n_affected_vertices")


def sin_surfaces(construction: str, points: int, surfaces: int, noisy_copies: int,
                 amplitude: float, seed: int, bandwidths: Sequence[float], distance: str,
                 workers: int = 1) -> tuple[list[dict], pd.DataFrame]:
    """The sin-surface experiments for one construction (`dnekit.synthetic.sin_surface`):
    `surfaces` re-triangulated surfaces (experiment ``remeshing``) and `noisy_copies` of the
    first one with U[-amplitude, amplitude] noise in the surface's own units (``noise``).

    The seeds do not depend on the construction, so both constructions share the points in
    the unit square. Also returns, per mesh and bandwidth, the largest vertex curvature and
    how many vertices exceed `SLIVER_CURVATURE`.
    """
    from .synthetic import sin_surface

    rows, affected = [], []

    def measured(mesh, experiment, variant, replicate):
        results = ariadne(mesh, bandwidths, distance, workers=workers)
        values = [("ariadne", r.bandwidth, r.total) for r in results]
        values.append(("dne", np.nan, dne(mesh, preset="molar").dne))
        rows.extend(variant_rows(mesh.path, experiment, variant, replicate, values))
        affected.extend({"specimen_id": mesh.path, "experiment": experiment,
                         "replicate": replicate, "bandwidth": r.bandwidth,
                         "max_curvature": float(r.curvature.max()),
                         "n_affected_vertices": int((r.curvature > SLIVER_CURVATURE).sum())}
                        for r in results)

    for replicate in range(surfaces):
        measured(sin_surface(points, replicate_seed(seed, "sin", replicate), construction),
                 "remeshing", "delaunay", replicate)
    base = sin_surface(points, replicate_seed(seed, "sin", 0), construction)
    for replicate in range(noisy_copies):
        noisy = add_uniform_noise(base, amplitude, replicate_seed(seed, "sin-noise", replicate),
                                  frame="raw")
        measured(noisy, "noise", f"uniform_{amplitude:g}_raw", replicate)
    return rows, pd.DataFrame(affected, columns=AFFECTED_COLUMNS)


def metric_label(metric: str, bandwidth: float) -> str:
    """'dne', 'rfi', or 'ariadne_0.08' for ariaDNE at a bandwidth."""
    return metric if np.isnan(bandwidth) else f"{metric}_{bandwidth:g}"


def labelled(metrics: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """The rows of one experiment, with a metric_label column."""
    rows = metrics[metrics.experiment == experiment].copy()
    rows["metric_label"] = [metric_label(m, b) for m, b in zip(rows.metric, rows.bandwidth,
                                                                strict=True)]
    return rows


def coefficients_of_variation(metrics: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """Per specimen and metric: CV = sd / mean over the experiment's variants (sample sd),
    and the largest percent change from the first variant."""
    out = []
    rows = labelled(metrics, experiment)
    for (specimen, label), group in rows.groupby(["specimen_id", "metric_label"], sort=True):
        values = group.value.to_numpy()
        out.append({"specimen_id": specimen, "metric": label, "n": len(values),
                    "mean": values.mean(), "cv": values.std(ddof=1) / values.mean(),
                    "max_percent_change": 100 * np.abs(values / values[0] - 1).max()})
    return pd.DataFrame(out)


def anova_and_tukey(values: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One-way ANOVA of each metric on diet, and Tukey HSD p-values for the diet pairs laid
    out as the paper's Table 3 (rows Fo-Fr, Fo-H, Fo-I, Fr-H, Fr-I, H-I; one column per
    metric). `values` has columns diet, metric_label, value."""
    import statsmodels.formula.api as smf
    from statsmodels.stats.anova import anova_lm
    from statsmodels.stats.multicomp import pairwise_tukeyhsd

    anova_rows, tukey = [], {}
    for label, group in values.groupby("metric_label", sort=True):
        table = anova_lm(smf.ols("value ~ C(diet)", data=group).fit())
        anova_rows.append({"metric": label, "F": table["F"].iloc[0],
                           "p": table["PR(>F)"].iloc[0], "df_between": table["df"].iloc[0],
                           "df_within": table["df"].iloc[1]})
        result = pairwise_tukeyhsd(group.value.to_numpy(), group.diet.to_numpy())
        names = result.groupsunique
        pairs = [(names[i], names[j]) for i in range(len(names)) for j in range(i + 1, len(names))]
        tukey[label] = {f"{DIET_ABBREVIATIONS.get(a, a)}-{DIET_ABBREVIATIONS.get(b, b)}": p
                        for (a, b), p in zip(pairs, result.pvalues, strict=True)}
    tukey_table = pd.DataFrame(tukey)
    tukey_table.index.name = "diet_pair"
    return pd.DataFrame(anova_rows), tukey_table.sort_index()


SIN_PREFIX = "synthetic_sin_surface"


def table1(metrics: pd.DataFrame) -> pd.DataFrame:
    """Mean coefficient of variation by metric and perturbation (the paper's Table 1):
    teeth for triangle count, re-meshing and noise, and each sin-surface construction
    apart (``sin_surface`` for the paper's literal one, ``sin_surface_trimmed``...)."""
    columns = {}
    is_sin = metrics.specimen_id.str.startswith(SIN_PREFIX)
    groups = [("teeth", metrics[~is_sin])] + [
        (specimen.removeprefix("synthetic_"), metrics[metrics.specimen_id == specimen])
        for specimen in sorted(metrics.specimen_id[is_sin].unique())]
    for experiment in ("triangle_count", "remeshing", "noise"):
        for label, subset in groups:
            cv = coefficients_of_variation(subset, experiment)
            if len(cv):
                columns[f"{experiment}_{label}"] = cv.groupby("metric").cv.mean()
    table = pd.DataFrame(columns)
    table = table.loc[label_order(table.index)]
    table.index.name = "metric"
    return table


def smoothing_series_table(metrics: pd.DataFrame) -> pd.DataFrame:
    """Value and value / raw for each smoothing iteration count."""
    rows = labelled(metrics, "smoothing_series")
    rows["iterations"] = rows.variant.astype(int)
    raw = rows[rows.iterations == 0].set_index("metric_label").value
    rows["over_raw"] = rows.value / raw.loc[rows.metric_label].to_numpy()
    return rows[["specimen_id", "metric_label", "iterations", "value", "over_raw"]].sort_values(
        ["metric_label", "iterations"], kind="mergesort").rename(columns={"metric_label": "metric"})


def table2(metrics: pd.DataFrame) -> pd.DataFrame:
    """Each smoothed value divided by the raw value, and the COV over the smoothed surfaces
    (the paper's Table 2), per specimen and metric."""
    rows = labelled(metrics, "smoothing")
    out = []
    for (specimen, label), group in rows.groupby(["specimen_id", "metric_label"], sort=True):
        values = dict(zip(group.variant, group.value, strict=True))
        raw = values.pop("raw")
        smoothed = np.array(list(values.values()))
        out.append({"specimen_id": specimen, "metric": label, "raw": raw,
                    **{f"{name}_over_raw": value / raw for name, value in values.items()},
                    "cov_smoothed": smoothed.std(ddof=1) / smoothed.mean()})
    table = pd.DataFrame(out)
    if len(table):
        order = {label: rank for rank, label in enumerate(label_order(table.metric))}
        table = table.sort_values(["specimen_id", "metric"], key=lambda column: column.map(
            order) if column.name == "metric" else column, kind="mergesort")
    return table.reset_index(drop=True)


# The perturbations every metric's robustness is ranked under, and ariaDNE's label that the
# ratios are taken to (the paper's bandwidth).
PERTURBATIONS = ("triangle_count", "remeshing", "noise", "smoothing", "smoothing_series")
REFERENCE_LABEL = "ariadne_0.08"


def robustness(table1: pd.DataFrame, table2: pd.DataFrame,
               series: pd.DataFrame) -> pd.DataFrame:
    """Every metric ranked by its mean coefficient of variation under each perturbation of
    the teeth (most robust first): Table 1's triangle count, re-meshing and noise, Table
    2's COV over the smoothing protocols, and the CV over the smoothing series' iteration
    counts; with the ratio to ariaDNE's (`REFERENCE_LABEL`) under the same perturbation.

    A CV compares a metric's spread with its mean, so a metric measured from an arbitrary
    zero (inclination, elevation) or with a mean near 0 (ARC of a flat crown) is not
    comparable with the others by it alone; ranks are by the CV's magnitude.
    """
    columns = {p: table1[f"{p}_teeth"] for p in PERTURBATIONS[:3]
               if f"{p}_teeth" in table1.columns}
    if len(table2):
        columns["smoothing"] = table2.groupby("metric").cov_smoothed.mean()
    if len(series):
        spread = series.groupby("metric").value.agg(lambda v: v.std(ddof=1) / v.mean())
        columns["smoothing_series"] = spread
    rows = []
    for perturbation, cv in columns.items():
        cv = cv.dropna()
        reference = cv.get(REFERENCE_LABEL, np.nan)
        ranked = cv.abs().sort_values(kind="mergesort").index
        for rank, label in enumerate(ranked, start=1):
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.float64(cv[label]) / reference
            rows.append({"perturbation": perturbation, "rank": rank, "metric": label,
                         "mean_cv": float(cv[label]), "over_ariadne": float(ratio)})
    return pd.DataFrame(rows, columns=["perturbation", "rank", "metric", "mean_cv",
                                       "over_ariadne"])


def robustness_wide(ranking: pd.DataFrame) -> pd.DataFrame:
    """The ranking as one row per metric (in the tables' order of metrics), each
    perturbation's mean CV, rank and ratio to ariaDNE side by side, and the mean rank (NaN
    for a metric missing from some perturbation, such as an ariaDNE bandwidth only some
    experiments compute: its ranks are not comparable)."""
    wide = pd.DataFrame(index=pd.Index(label_order(ranking.metric), name="metric"))
    for perturbation, group in ranking.groupby("perturbation", sort=False):
        group = group.set_index("metric")
        wide[f"{perturbation}_cv"] = group.mean_cv
        wide[f"{perturbation}_rank"] = group["rank"]
        wide[f"{perturbation}_over_ariadne"] = group.over_ariadne
    ranks = wide[[c for c in wide.columns if c.endswith("_rank")]]
    wide.insert(0, "mean_rank", ranks.mean(axis=1, skipna=False))
    return wide.reset_index()


def beside_published(ours: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Our table with the published value beside each cell.

    `ours` is indexed by row name; `published` maps row name -> column name -> value, with
    None where the paper gives no value or it has not been transcribed. Each of our columns
    c becomes the pair c, c_paper (NaN where nothing is published); rows and columns the
    paper does not have are kept, so nothing of ours is hidden.
    """
    out = pd.DataFrame(index=ours.index)
    for column in ours.columns:
        out[column] = ours[column]
        out[f"{column}_paper"] = [
            np.nan if (value := published.get(row, {}).get(column)) is None else float(value)
            for row in ours.index]
    return out


def table2_by_genus(table: pd.DataFrame, specimens: pd.DataFrame) -> pd.DataFrame:
    """Table 2 indexed 'Genus metric' (as the paper's Table 2 lists one specimen per genus).

    A synthetic genus stands beside the real genus it mirrors: 'synthetic_alouatta' is
    compared with the paper's Alouatta.
    """
    genus = specimens.set_index("specimen_id").genus
    names = [genus.get(s, s).removeprefix("synthetic_").capitalize() for s in table.specimen_id]
    out = table.drop(columns=["specimen_id", "metric"])
    out.index = pd.Index([f"{name} {metric}" for name, metric in
                          zip(names, table.metric, strict=True)], name="genus_metric")
    return out


def unmatched_published(ours: pd.DataFrame, published: dict) -> list[str]:
    """'row / column' of each published number with no cell of ours to stand beside (a
    misspelt name, or a row or column this configuration does not compute)."""
    return [f"{row} / {column}" for row, columns in published.items()
            for column, value in columns.items()
            if value is not None and (row not in ours.index or column not in ours.columns)]


def count_published(published: dict) -> tuple[int, int]:
    """(cells with a number, all cells) of a nested mapping of published values."""
    leaves = [value for row in published.values() for value in row.values()]
    return sum(value is not None for value in leaves), len(leaves)

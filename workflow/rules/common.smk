# Sample sheet, specimen lists and input functions shared by the rules.
import hashlib
from pathlib import Path

import pandas as pd
import yaml
from dnekit.sheet import read_sample_sheet
from dnekit.synthetic import GENERA


def synthetic_specimens():
    individuals = config["specimens"]["synthetic"]["individuals"]
    return pd.DataFrame(
        [{"specimen_id": f"{genus}_{n:02d}", "path": f"resources/synthetic/{genus}_{n:02d}.ply",
          "genus": genus, "diet": diet, "source": "synthetic"}
         for genus, (diet, _) in GENERA.items() for n in range(1, individuals + 1)])


def real_specimens():
    # Every problem of the sheet at once, line by line (dnekit.sheet). A specimen of
    # unknown diet (a fossil) gets every metric and experiment, is left out of the ANOVA,
    # Tukey and model fitting, and is classified.
    table = read_sample_sheet(config["specimens"]["sheet"])
    return table[["specimen_id", "path", "genus", "diet", "source"]]


def specimen_table():
    chosen = config["specimens"]["use"]
    parts = []
    if chosen in ("synthetic", "both"):
        parts.append(synthetic_specimens())
    if chosen in ("real", "both"):
        parts.append(real_specimens())
    table = pd.concat(parts, ignore_index=True)
    for row in table.itertuples(index=False):
        validate(dict(row._asdict()), "../schemas/specimens.schema.yaml")
    duplicated = table.specimen_id[table.specimen_id.duplicated()].tolist()
    if duplicated:
        raise ValueError(f"specimen ids used twice: {', '.join(duplicated)}")
    if len(table) == 0:
        raise ValueError("no specimens: set specimens.use or add rows to the sample sheet")
    return table.set_index("specimen_id", drop=False)


SPECIMENS = specimen_table()
SPECIMEN_TABLE = "results/specimens.tsv"


def specimen_tsv():
    return SPECIMENS[["specimen_id", "path", "genus", "diet", "source"]].to_csv(
        sep="\t", index=False)


def specimen_digest():
    return hashlib.sha256(specimen_tsv().encode()).hexdigest()[:16]
# One specimen per genus (the first listed) for the smoothing experiment.
SMOOTHED = SPECIMENS.groupby("genus", sort=True).specimen_id.first().tolist()
EXPERIMENTS = ("triangle_count", "remeshing", "noise", "diet", "eps_profile")
SERIES_SPECIMEN = SPECIMENS.specimen_id.iloc[0]
BOUNDARY_SPECIMENS = SPECIMENS.specimen_id.iloc[: config["experiments"]["boundary"]["specimens"]].tolist()

SIN_CONSTRUCTIONS = config["experiments"]["sin_surface"]["constructions"]


def remeshing_panel():
    """The donors of correspondence re-meshing when `donors: panel`: the configured ids,
    or else the first specimen of each genus in sheet order, at most `panel_size` of them
    (so that adding a specimen to the sheet leaves every other specimen's jobs alone)."""
    settings = config["experiments"]["remeshing"]
    panel = settings.get("panel") or (
        SPECIMENS.drop_duplicates("genus").specimen_id.tolist()[: settings["panel_size"]])
    unknown = [donor for donor in panel if donor not in SPECIMENS.index]
    if unknown:
        raise ValueError(f"experiments.remeshing.panel: no specimen {', '.join(unknown)} "
                         "in this study")
    return panel


def remeshing_donors(specimen):
    """The donors whose triangles are carried onto `specimen` (none unless the method is
    correspondence): every other specimen (`donors: all`, the paper's design) or the panel."""
    settings = config["experiments"]["remeshing"]
    if settings["method"] != "correspondence":
        return []
    donors = SPECIMENS.specimen_id.tolist() if settings["donors"] == "all" else REMESHING_PANEL
    return [donor for donor in donors if donor != specimen]


REMESHING_PANEL = remeshing_panel()

TABLE_NAMES = ("metrics", "table1_robustness_cv", "supplementary_cv_triangle_count",
               "supplementary_cv_remeshing", "supplementary_cv_noise", "table2_smoothing",
               "smoothing_series", "boundary_energy", "anova", "table3_tukey",
               "remeshing_transfers", "sin_surface_affected_vertices", "claims", "robustness")
TABLES = [f"results/{name}.{ext}" for name in TABLE_NAMES for ext in ("csv", "md")]


PAPER_VALUES = config.get("paper_values", "config/paper_values.yaml")
with open(PAPER_VALUES) as stream:
    validate(yaml.safe_load(stream), "../schemas/paper_values.schema.yaml")


def raw_mesh(wildcards):
    return SPECIMENS.loc[wildcards.specimen, "path"]


def config_hash():
    return hashlib.sha256(repr(sorted(config.items())).encode()).hexdigest()[:16]

# Sample sheet, specimen lists and input functions shared by the rules.
import hashlib
from pathlib import Path

import pandas as pd
import yaml
from dnekit.experiments import EXPERIMENTS
from dnekit.jobs import load_plugins
from dnekit.sheet import read_sample_sheet
from dnekit.synthetic import GENERA

# Modules that register metrics or experiments of one's own (config.yaml, plugins).
load_plugins(config.get("plugins", []))


def synthetic_specimens():
    individuals = config["specimens"]["synthetic"]["individuals"]
    return pd.DataFrame(
        [
            {
                "specimen_id": f"{genus}_{n:02d}",
                "path": f"resources/synthetic/{genus}_{n:02d}.ply",
                "genus": genus,
                "diet": diet,
                "source": "synthetic",
            }
            for genus, (diet, _) in GENERA.items()
            for n in range(1, individuals + 1)
        ]
    )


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
        sep="\t", index=False
    )


def specimen_digest():
    return hashlib.sha256(specimen_tsv().encode()).hexdigest()[:16]


def experiment_settings(name):
    """config["experiments"][...] of a registered experiment ({} where it has none)."""
    return config["experiments"].get(EXPERIMENTS[name].settings_key, {})


def experiment_specimens(name):
    """The specimens a registered experiment runs on (every one, one per genus, ...)."""
    return EXPERIMENTS[name].specimens(SPECIMENS, experiment_settings(name))


def experiment_path(name, output="rows"):
    """Where a registered experiment's job writes an output: its rows under
    results/experiments/NAME, any further table under results/experiments/NAME_OUTPUT."""
    folder = name if output == "rows" else f"{name}_{output}"
    return f"results/experiments/{folder}/{{specimen}}.csv"


def every_experiment_output():
    """{NAME or NAME_OUTPUT: the files of every specimen it runs on}: what rule tables reads."""
    return {
        name if output == "rows" else f"{name}_{output}": expand(
            experiment_path(name, output), specimen=experiment_specimens(name)
        )
        for name, experiment in EXPERIMENTS.items()
        for output in experiment.outputs
    }


def experiment_input(name):
    experiment = EXPERIMENTS[name]
    mesh = raw_mesh if experiment.reads == "raw" else "resources/prepared/{specimen}.ply"
    if not experiment.uses_donors:
        return {"mesh": mesh, "donors": []}
    return {
        "mesh": mesh,
        "donors": lambda wildcards: expand(
            "resources/prepared/{donor}.ply", donor=remeshing_donors(wildcards.specimen)
        ),
    }


def experiment_donor_ids(name):
    if not EXPERIMENTS[name].uses_donors:
        return lambda wildcards: []
    return lambda wildcards: remeshing_donors(wildcards.specimen)


SERIES_SPECIMEN = experiment_specimens("smoothing_series")[0]

SIN_CONSTRUCTIONS = config["experiments"]["sin_surface"]["constructions"]


def remeshing_panel():
    """The donors of correspondence re-meshing when `donors: panel`: the configured ids,
    or else the first specimen of each genus in sheet order, at most `panel_size` of them
    (so that adding a specimen to the sheet leaves every other specimen's jobs alone)."""
    settings = config["experiments"]["remeshing"]
    panel = settings.get("panel") or (
        SPECIMENS.drop_duplicates("genus").specimen_id.tolist()[: settings["panel_size"]]
    )
    unknown = [donor for donor in panel if donor not in SPECIMENS.index]
    if unknown:
        raise ValueError(
            f"experiments.remeshing.panel: no specimen {', '.join(unknown)} " "in this study"
        )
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

TABLE_NAMES = (
    "metrics",
    "table1_robustness_cv",
    *(f"supplementary_cv_{name}" for name, e in EXPERIMENTS.items() if e.cv),
    "table2_smoothing",
    "smoothing_series",
    "boundary_energy",
    "anova",
    "table3_tukey",
    "remeshing_transfers",
    "sin_surface_affected_vertices",
    "claims",
    "robustness",
)
TABLES = [f"results/{name}.{ext}" for name in TABLE_NAMES for ext in ("csv", "md")]


PAPER_VALUES = config.get("paper_values", "config/paper_values.yaml")
with open(PAPER_VALUES) as stream:
    check_settings(
        yaml.safe_load(stream),
        "workflow/schemas/paper_values.schema.yaml",
        PAPER_VALUES,
    )


def raw_mesh(wildcards):
    return SPECIMENS.loc[wildcards.specimen, "path"]


def config_hash():
    from dnekit.summary import config_hash as digest

    return digest(config)


def write_logged(path, payload, log):
    """Write a rule's one output atomically and say so in its log."""
    from dnekit.writing import write_atomically

    write_atomically(Path(path), payload)
    Path(log).write_text(f"{path}: {len(payload)} bytes written\n")


def plotly_javascript():
    from plotly.offline import get_plotlyjs

    return get_plotlyjs().encode()

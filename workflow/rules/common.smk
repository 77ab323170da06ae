# Sample sheet, specimen lists and input functions shared by the rules.
import hashlib
from pathlib import Path

import pandas as pd
import yaml
from dnekit.study.experiments import EXPERIMENTS
from dnekit.study.jobs import load_plugins
from dnekit.prep.protocols import PROTOCOLS
from dnekit.study.sheet import read_sample_sheet
from dnekit.study.synthetic import GENERA
from snakemake.exceptions import WorkflowError

# Modules that register metrics or experiments of one's own (config.yaml, plugins).
load_plugins(config.get("plugins", []))


def synthetic_specimens():
    individuals = config["specimens"]["synthetic"]["individuals"]
    return pd.DataFrame(
        [
            {
                "specimen_id": f"{genus}_{n:02d}",
                "path": f"{SYNTHETIC_FOLDER}{genus}_{n:02d}.ply",
                "genus": genus,
                "diet": diet,
                "source": "synthetic",
            }
            for genus, (diet, _) in GENERA.items()
            for n in range(1, individuals + 1)
        ]
    )


def real_specimens():
    # Every problem of the sheet at once, line by line (dnekit.study.sheet). A specimen of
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


# Every specimen of the sheet is read before any job (dnekit.study.sheet_check): a problem stops
# the study with every problem of every specimen at once (specimens.on_problem: stop), or
# leaves those specimens out, listed with their reasons (exclude). The synthetic molars are
# made by the workflow itself, and checked by rule specimen_checks once they are.
ON_PROBLEM = config["specimens"].get("on_problem", "stop")
REPAIR = config["prepare"].get("repair", False)
# A registered preparation protocol in place of the cleaning and decimation to
# analysis_faces (config prepare.protocol; dnekit prep protocol --list).
PROTOCOL = config["prepare"].get("protocol")
# Each specimen cut by a plane first, the side kept (config prepare.cut; molaR's plyPlaneCut).
CUT = config["prepare"].get("cut")
if CUT is not None:
    from dnekit.errors import ParameterError
    from dnekit.prep.cutting import parse_plane

    try:  # a bad plane stops the study before any job
        parse_plane(CUT["plane"])
    except ParameterError as error:
        raise WorkflowError(f"prepare.cut: {error}") from None
if PROTOCOL is not None and PROTOCOL not in PROTOCOLS:
    raise WorkflowError(
        f"prepare.protocol: unknown protocol {PROTOCOL!r}; choose one of "
        f"{', '.join(PROTOCOLS)} (dnekit prep protocol --list), or null"
    )
CHECKS_FOLDER = Path("resources/checks")
SYNTHETIC_FOLDER = "resources/synthetic/"


def experiments_on(specimen, table):
    """{experiment: settings} of the experiments that run on a specimen of this table."""
    return {
        name: experiment_settings(name)
        for name, experiment in EXPERIMENTS.items()
        if specimen in experiment.runs_on(table, experiment_settings(name))
    }


def usable_specimens(table):
    """The specimens the study can use, and the check rows of those it leaves out."""
    from dnekit.study.sheet_check import check_specimens, problems_message

    current, excluded = table, []
    while True:
        given = current[~current.path.str.startswith(SYNTHETIC_FOLDER)]
        checks = check_specimens(
            given,
            lambda specimen: experiments_on(specimen, current),
            repair=REPAIR,
            cache=CHECKS_FOLDER / "cache.tsv",
        )
        bad = checks[checks.problems != ""]
        if bad.empty:
            break
        if ON_PROBLEM == "stop":
            raise WorkflowError(problems_message(checks, config["specimens"]["sheet"]))
        excluded.append(bad)
        current = current.drop(bad.specimen_id)
        # First specimens of a genus or of the sheet may change: checked again.
    if current.empty:
        raise WorkflowError(
            problems_message(pd.concat(excluded), config["specimens"]["sheet"])
            + "\nno specimen is left for the study"
        )
    return current, pd.concat(excluded) if excluded else None


def paired_surfaces():
    """{specimen: its second surface} of the sheet's `edj_path` (config specimens.use real
    or both), for the specimens the study uses."""
    from dnekit.study.sheet import PAIRED

    if config["specimens"]["use"] not in ("real", "both"):
        return {}
    sheet = read_sample_sheet(config["specimens"]["sheet"])
    if PAIRED not in sheet.columns:
        return {}
    chosen = sheet[(sheet[PAIRED] != "") & sheet.specimen_id.isin(SPECIMENS.specimen_id)]
    return dict(zip(chosen.specimen_id, chosen[PAIRED]))


def specimen_tsv():
    return SPECIMENS[["specimen_id", "path", "genus", "diet", "source"]].to_csv(
        sep="\t", index=False
    )


def specimen_digest():
    return hashlib.sha256(specimen_tsv().encode()).hexdigest()[:16]


def experiment_settings(name):
    """config["experiments"][...] of a registered experiment ({} where it has none)."""
    return config["experiments"].get(EXPERIMENTS[name].settings_key, {})


# What an experiment's own settings must satisfy beyond the schema (registered protocol
# names...), asked of every experiment before any specimen is read.
for _name, _experiment in EXPERIMENTS.items():
    if _experiment.settings_problem is not None:
        _problem = _experiment.settings_problem(experiment_settings(_name))
        if _problem is not None:
            raise WorkflowError(_problem)

SPECIMENS, EXCLUDED = usable_specimens(specimen_table())
SPECIMEN_TABLE = "results/specimens.tsv"
# The checks of the specimens left out, as a file that rule specimen_checks reads (written
# only when they change, so that it reruns only then).
EXCLUDED_TABLE = str(CHECKS_FOLDER / "excluded.tsv")


def write_excluded():
    from dnekit.writing import write_atomically

    table = EXCLUDED if EXCLUDED is not None else pd.DataFrame(columns=["specimen_id"])
    payload = table.to_csv(sep="\t", index=False).encode()
    path = Path(EXCLUDED_TABLE)
    if not path.is_file() or path.read_bytes() != payload:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, payload)


write_excluded()


def experiment_specimens(name):
    """The specimens a registered experiment runs on (every one, one per genus, ...)."""
    return EXPERIMENTS[name].runs_on(SPECIMENS, experiment_settings(name))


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


# What waits for the check of every specimen (by specimen_checks), preparation and the
# experiments that read the full mesh. Ancient: a change of another specimen's check does
# not make them run again.
CHECKED = ancient("results/specimen_checks.csv")


def experiment_input(name):
    experiment = EXPERIMENTS[name]
    mesh = raw_mesh if experiment.reads == "raw" else "resources/prepared/{specimen}.ply"
    checked = [CHECKED] if experiment.reads == "raw" else []
    if not experiment.uses_donors:
        return {"mesh": mesh, "donors": [], "checked": checked}
    donor = donor_map_path if experiment.donor_maps else prepared_path
    return {
        "mesh": mesh,
        "checked": checked,
        "donors": lambda wildcards: [
            donor(donor_id) for donor_id in remeshing_donors(wildcards.specimen, name)
        ],
    }


def prepared_path(specimen):
    return f"resources/prepared/{specimen}.ply"


def donor_map_path(specimen):
    """Where rule prepare writes a specimen's crown map as a re-meshing donor
    (`dnekit.prep.correspondence.write_donor_map`): made once a specimen, read by the jobs of
    every specimen it is carried onto."""
    return f"resources/prepared/{specimen}.donor_map.npz"


def experiment_donor_ids(name):
    if not EXPERIMENTS[name].uses_donors:
        return lambda wildcards: []
    return lambda wildcards: remeshing_donors(wildcards.specimen, name)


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


def remeshing_donors(specimen, experiment="remeshing"):
    """The donors whose triangles are carried onto `specimen` (for the re-meshing itself,
    none unless its method is correspondence): every other specimen (`donors: all`, the
    paper's design) or the panel."""
    settings = config["experiments"]["remeshing"]
    if experiment == "remeshing" and settings["method"] != "correspondence":
        return []
    donors = SPECIMENS.specimen_id.tolist() if settings["donors"] == "all" else REMESHING_PANEL
    return [donor for donor in donors if donor != specimen]


REMESHING_PANEL = remeshing_panel()


def makes_donor_maps():
    """Whether an experiment that takes its donors' crown maps runs with donors."""
    return any(
        experiment.donor_maps
        and any(remeshing_donors(specimen, name) for specimen in experiment_specimens(name))
        for name, experiment in EXPERIMENTS.items()
    )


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
    "protocol_agreement",
    "protocol_diet",
    "protocol_cv",
    "remeshing_quality",
    "remeshing_quality_transfers",
)
TABLES = [f"results/{name}.{ext}" for name in TABLE_NAMES for ext in ("csv", "md")]


PAPER_VALUES = config.get("paper_values", "config/paper_values.yaml")
with open(PAPER_VALUES) as stream:
    check_settings(
        yaml.safe_load(stream),
        "workflow/schemas/paper_values.schema.yaml",
        PAPER_VALUES,
    )


def given_mesh(wildcards):
    """The specimen's file as the sheet gives it."""
    return SPECIMENS.loc[wildcards.specimen, "path"]


def raw_mesh(wildcards):
    """The specimen's full mesh as the study reads it: the file, or its repair
    (prepare.repair)."""
    if REPAIR:
        return f"resources/repaired/{wildcards.specimen}.ply"
    return given_mesh(wildcards)


def config_hash():
    from dnekit.provenance import config_hash as digest

    return digest(config)


def write_logged(path, payload, log):
    """Write a rule's one output atomically and say so in its log."""
    from dnekit.writing import write_atomically

    write_atomically(Path(path), payload)
    Path(log).write_text(f"{path}: {len(payload)} bytes written\n")


def plotly_javascript():
    from plotly.offline import get_plotlyjs

    return get_plotlyjs().encode()

"""What the app (`dnekit.app`) measures and records, apart from its page: the settings a lab
keeps, the options they give the batch layer (`dnekit.commands.batch`), the `dnekit metrics` command
line that reproduces a table byte for byte, the run record, and the measurement of one file
in a worker process.

The app saves each added mesh under its own file name in one folder and measures it there,
so its table's ``file`` column is what ``dnekit metrics`` writes when run in that folder on
the same names: the command of `command_line`.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import shlex
import warnings
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from ..errors import DnekitError, ParameterError
from ..metrics.registry import METRICS
from ..presets import PAPER_BANDWIDTH

# The conventions of the programs (what `--preset`, `--opc-preset` and `--rfi-preset` take):
# exact is dnekit's own footprint for RFI, the other metrics then molaR's.
CONVENTIONS = ("molar", "morphotester", "doolkit", "exact")
PREPARATIONS = ("none", "decimate", "smooth", "cut", "crop", "border")
# doolkit's oedist: the closest point of the enamel-dentine junction, or along the normal.
THICKNESS_METHODS = ("closest", "ray")
THICKNESS_TABLE = "dnekit-thickness.csv"
PREPARED_FOLDER = "prepared"
SETTINGS_VERSION = 1
TOKEN_KEY = "token"
# A spreadsheet runs a cell that begins so (OWASP's rule); the app's tables never do.
SPREADSHEET_SAFE = "--spreadsheet-safe"


@dataclass(frozen=True)
class AppSettings:
    """Every choice of the app's page: saved to a file and loaded again, so that a lab
    measures the same way next month."""

    metrics: tuple[str, ...] = ("ariadne", "dne", "rfi", "opcr")
    convention: str = "molar"
    bandwidths: tuple[float, ...] = (PAPER_BANDWIDTH,)
    distance: str = "geodesic"
    orient: str = "cervix"
    # An optional preparation before measuring (`dnekit prep`): none, decimate, smooth, or
    # a plane cut (the side kept).
    prepare: str = "none"
    prepare_faces: int = 10_000
    smooth_method: str = "hc_laplacian"
    smooth_iterations: int = 3
    cut_plane: str = "z=0"
    cut_keep: str = "above"
    # doolkit's crop by a face value (the faces above or below a threshold, strictly), and
    # its border (the faces with a corner on the boundary) removed.
    crop_by: str = "elevation"
    crop_keep: str = "above"
    crop_threshold: float = 0.0
    # The enamel thickness of a file paired with its enamel-dentine junction.
    thickness_method: str = "closest"
    max_file_mb: float = 200.0
    # Every file of one session (meshes, prepared copies, views, maps) together.
    max_session_mb: float = 2000.0
    version: int = field(default=SETTINGS_VERSION)

    def checked(self) -> AppSettings:
        """The settings, or a ParameterError saying what is wrong with them."""
        from ..mesh.distances import DISTANCES
        from ..presets import ORIENTATIONS

        unknown = sorted(set(self.metrics) - set(METRICS))
        if unknown or not self.metrics:
            raise ParameterError(f"unknown metrics {', '.join(unknown) or '(none chosen)'}")
        if self.convention not in CONVENTIONS:
            raise ParameterError(f"unknown convention {self.convention!r}")
        if self.distance not in DISTANCES or self.orient not in ORIENTATIONS:
            raise ParameterError(f"unknown distance or orientation: {self.distance}, {self.orient}")
        if not self.bandwidths or any(not (b > 0) for b in self.bandwidths):
            raise ParameterError("bandwidths must be positive numbers")
        if len(set(self.bandwidths)) < len(self.bandwidths):
            raise ParameterError("a bandwidth is given twice")
        from ..presets import SMOOTHING_METHODS

        if self.prepare not in PREPARATIONS or self.smooth_method not in SMOOTHING_METHODS:
            raise ParameterError(f"unknown preparation: {self.prepare}, {self.smooth_method}")
        if self.prepare_faces < 4 or self.smooth_iterations < 1:
            raise ParameterError("a preparation needs at least 4 faces and 1 iteration")
        from ..prep.cutting import parse_plane

        parse_plane(self.cut_plane)  # a ParameterError saying how a plane is written
        if self.cut_keep not in ("above", "below"):
            raise ParameterError(f"a cut keeps the side above or below, not {self.cut_keep!r}")
        from ..metrics.networks import FACE_VALUES

        if self.crop_by not in FACE_VALUES or self.crop_keep not in ("above", "below"):
            raise ParameterError(
                f"a crop keeps the faces above or below a threshold of {', '.join(FACE_VALUES)}"
                f", not {self.crop_keep} of {self.crop_by}"
            )
        if not math.isfinite(self.crop_threshold):
            raise ParameterError(f"a crop's threshold is a number, not {self.crop_threshold}")
        if self.thickness_method not in THICKNESS_METHODS:
            raise ParameterError(
                f"the thickness is measured to the closest point or along the normal (ray), "
                f"not {self.thickness_method!r}"
            )
        if not (0 < self.max_file_mb <= self.max_session_mb < float("inf")):
            raise ParameterError(
                "the limits must be positive numbers, a file's no larger than a session's: "
                f"max_file_mb {self.max_file_mb:g}, max_session_mb {self.max_session_mb:g}"
            )
        return self


def settings_from(data: dict) -> AppSettings:
    """Settings from a saved file's or a run record's JSON (its ``settings``); a saved
    file's ``token`` (the app's fixed secret, `load_token`) is not a measuring setting."""
    if not isinstance(data, dict):
        raise ParameterError("not settings of dnekit app: not a JSON object")
    data = data.get("settings", data)
    if not isinstance(data, dict):
        raise ParameterError("not settings of dnekit app: its settings are not an object")
    data = {k: v for k, v in data.items() if k != TOKEN_KEY}
    known = {f.name for f in fields(AppSettings)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ParameterError(f"not settings of dnekit app: {', '.join(unknown)}")
    values = dict(data)
    for name in ("metrics", "bandwidths"):
        if name in values:
            if not isinstance(values[name], list | tuple):
                raise ParameterError(f"not settings of dnekit app: {name} is not a list")
            values[name] = tuple(values[name])
    try:
        return AppSettings(**values).checked()
    except TypeError as error:  # a number where a text was expected, and so on
        raise ParameterError(f"not settings of dnekit app: {error}") from None


def save_settings(settings: AppSettings, path: Path) -> None:
    """Write the settings; a fixed token the file holds is kept, and the file is then
    readable by its owner only."""
    from ..writing import write_atomically

    path = Path(path)
    data = asdict(settings)
    token = load_token(path) if path.is_file() else None
    if token:
        data[TOKEN_KEY] = token
    write_atomically(path, (json.dumps(data, indent=1) + "\n").encode())
    if token:
        path.chmod(0o600)


def load_token(path: Path) -> str | None:
    """The fixed secret the settings file gives the app (``"token"``), for a lab server
    whose address is bookmarked; None where it gives none."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        token = json.loads(path.read_text()).get(TOKEN_KEY)
    except (ValueError, AttributeError):
        return None  # load_settings says what is wrong with the file
    if token is None:
        return None
    from .guard import checked_token

    return checked_token(token, f"{path}: token")


def load_settings(path: Path) -> AppSettings:
    """The saved settings, the defaults where no file was saved yet."""
    path = Path(path)
    if not path.is_file():
        return AppSettings()
    try:
        return settings_from(json.loads(path.read_text()))
    except (ValueError, TypeError) as error:
        raise ParameterError(f"{path}: not dnekit app settings ({error})") from None


def default_settings_file() -> Path:
    base = os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config"
    return Path(base) / "dnekit" / "app-settings.json"


def metric_arguments(settings: AppSettings) -> list[str]:
    """The `dnekit metrics` options that give these settings (the files apart)."""
    preset = "molar" if settings.convention == "exact" else settings.convention
    arguments = ["--metrics", ",".join(settings.metrics), "--preset", preset]
    arguments += ["--opc-preset", preset, "--rfi-preset", settings.convention]
    arguments += ["--bandwidth", *(f"{b:g}" for b in settings.bandwidths)]
    arguments += ["--distance", settings.distance, "--orient", settings.orient]
    return arguments


def options(settings: AppSettings, workers: int = 1):
    """The batch layer's options for these settings: `dnekit metrics`'s parsed arguments,
    with --keep-going as the recorded command has it (a metric that stops on one mesh,
    molaR's RFI, is left empty with its reason)."""
    from ..commands.parser import build_parser as _parser

    return _parser().parse_args(
        [
            "metrics",
            "<mesh>",
            *metric_arguments(settings),
            "--keep-going",
            "--workers",
            str(workers),
        ]
    )


def measured_name(settings: AppSettings, name: str) -> str:
    """The file a mesh is measured as: itself, or its prepared copy (binary PLY) in
    `PREPARED_FOLDER`."""
    if settings.prepare == "none":
        return name
    if name.lower().endswith(".ply"):
        return f"{PREPARED_FOLDER}/{name}"
    stem = name
    while len((stem + ".ply").encode("utf-8")) > 255:  # within a file name's 255 bytes
        stem = stem[:-1]
    return f"{PREPARED_FOLDER}/{stem}.ply"


def preparation_arguments(settings: AppSettings, name: str) -> list[str]:
    """The `dnekit prep` command (without its program name) that prepares one mesh."""
    target = measured_name(settings, name)
    # The files after "--": a name that begins with "-" is not an option.
    if settings.prepare == "decimate":
        return ["prep", "decimate", "--faces", str(settings.prepare_faces), "--", name, target]
    if settings.prepare == "cut":
        # --plane=VALUE: a plane such as -1,0,0,2 begins with "-", not an option
        plane = [f"--plane={settings.cut_plane}", "--keep", settings.cut_keep]
        return ["prep", "cut", *plane, "--", name, target]
    if settings.prepare == "crop":
        # repr: the threshold's every digit (a float read back is the same float)
        kept = f"--{settings.crop_keep}={float(settings.crop_threshold)!r}"
        return ["prep", "crop", "--by", settings.crop_by, kept, "--", name, target]
    if settings.prepare == "border":
        return ["prep", "border", "--remove", "--", name, target]
    return ["prep", "smooth", "--method", settings.smooth_method] + [
        "--iterations",
        str(settings.smooth_iterations),
        "--",
        name,
        target,
    ]


def thickness_arguments(settings: AppSettings, pairs: list[tuple[str, str]]) -> list[str]:
    """The `dnekit thickness` command (without its program name) of the paired files
    (outer enamel surface, enamel-dentine junction), on their measured copies."""
    ray = ["--ray"] if settings.thickness_method == "ray" else []
    measured = [measured_name(settings, name) for pair in pairs for name in pair]
    words = ["thickness", *ray, "--keep-going", SPREADSHEET_SAFE, "--output", THICKNESS_TABLE]
    return [*words, "--", *measured]


def commands(
    settings: AppSettings, names: list[str], pairs: list[tuple[str, str]] = ()
) -> list[str]:
    """The commands that reproduce the app's tables byte for byte, run one after the other
    in the folder that holds the meshes under these names: each mesh's preparation, if one
    was chosen, the enamel thickness of the paired files (outer enamel surface, enamel-
    dentine junction), if any, then `dnekit metrics` (the last)."""
    prepared = (
        []
        if settings.prepare == "none"
        else [shlex.join(["dnekit", *preparation_arguments(settings, name)]) for name in names]
    )
    if pairs:
        prepared.append(shlex.join(["dnekit", *thickness_arguments(settings, list(pairs))]))
    words = ["dnekit", "metrics", *metric_arguments(settings), "--keep-going", SPREADSHEET_SAFE]
    measured = [measured_name(settings, name) for name in names]
    return [*prepared, shlex.join([*words, "--output", "dnekit-metrics.csv", "--", *measured])]


def command_line(settings: AppSettings, names: list[str]) -> str:
    """The `dnekit metrics` command of `commands` (the last)."""
    return commands(settings, names)[-1]


def run_record(
    settings: AppSettings,
    folder: Path,
    names: list[str],
    failures: dict,
    digests: dict | None = None,
    groups: dict | None = None,
    given_names: dict | None = None,
    pairs: list[tuple[str, str]] = (),
    thickness_failures: dict | None = None,
) -> dict:
    """The batch layer's run record (`dnekit.commands.batch.run_record`) of a table of the
    app: every setting, and the commands that reproduce it in the folder that holds the meshes; with
    the SHA-256 the app already has (`digests`), each file's group, the name a file was
    given where the app kept it under another (a second file of one name), and the paired
    files whose enamel thickness was measured (with the pairs that failed and why)."""
    from ..commands.batch import run_record as record

    made = record(
        names, failures, asdict(settings), commands(settings, names, pairs), folder, digests
    )
    if pairs:
        made["pairs"] = [{"oes": oes, "edj": edj} for oes, edj in pairs]
        made["thickness_failed"] = dict(thickness_failures or {})
    for mesh in made["meshes"]:
        if groups and groups.get(mesh["file"]):
            mesh["group"] = groups[mesh["file"]]
        if given_names and given_names.get(mesh["file"], mesh["file"]) != mesh["file"]:
            mesh["given_name"] = given_names[mesh["file"]]
    return made


def measure_file(folder: str, name: str, settings: dict) -> tuple[str, object, list[str]]:
    """One mesh's row of `dnekit metrics`, measured in a worker process: ("ok", row,
    warnings) or ("error", the one-line reason, warnings). Run in `folder`, on the file's
    name, as the reproducing command is."""
    from ..commands import batch

    os.chdir(folder)
    chosen = AppSettings(**settings)
    parsed = options(chosen)
    metrics = [METRICS[metric] for metric in batch.chosen_metrics(",".join(chosen.metrics))]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if chosen.prepare != "none":
                _prepare(chosen, name)
            row = batch.metrics_row(metrics, parsed, measured_name(chosen, name))
        except DnekitError as error:
            return "error", str(error), [str(w.message) for w in caught]
    return "ok", row, [str(w.message) for w in caught]


def measure_pair(folder: str, oes: str, edj: str, settings: dict) -> tuple[str, object, list[str]]:
    """The enamel thickness row of one pair (`dnekit thickness`) in a worker process, on
    the files as they were measured (their prepared copies, if a preparation was chosen):
    ("ok", row, warnings) or ("error", the one-line reason, warnings)."""
    from ..commands import batch

    os.chdir(folder)
    chosen = AppSettings(**settings)
    ray = chosen.thickness_method == "ray"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            row = batch.thickness_row(measured_name(chosen, oes), measured_name(chosen, edj), ray)
        except DnekitError as error:
            return "error", str(error), [str(w.message) for w in caught]
    return "ok", row, [str(w.message) for w in caught]


def _prepare(settings: AppSettings, name: str) -> None:
    """The mesh's prepared copy, as its `dnekit prep` command makes it."""
    from ..commands import actions
    from ..commands.arguments import check_arguments
    from ..commands.parser import build_parser as _parser

    Path(PREPARED_FOLDER).mkdir(exist_ok=True)
    arguments = _parser().parse_args(preparation_arguments(settings, name))
    check_arguments(arguments)
    with contextlib.redirect_stderr(io.StringIO()):  # the command's report of what it did
        getattr(actions, arguments.action)(arguments)

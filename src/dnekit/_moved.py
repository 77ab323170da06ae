"""The import paths of dnekit's modules before they moved into layers (0.1.0), kept alive
for users' plugins and notebooks: ``import dnekit.dne`` gives the module that is now
`dnekit.metrics.dne` (the same module object, so that what is patched on one is patched on
both), with a DeprecationWarning that names the new path. `dnekit.experiments`, the
experiments' plugin API, is a public path and says nothing.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

MOVED = {
    "dnekit.actions": "dnekit.commands.actions",
    "dnekit.agreement": "dnekit.study.agreement",
    "dnekit.app_files": "dnekit.app.files",
    "dnekit.app_guard": "dnekit.app.guard",
    "dnekit.app_jobs": "dnekit.app.jobs",
    "dnekit.app_look": "dnekit.app.look",
    "dnekit.app_page": "dnekit.app.page",
    "dnekit.app_runs": "dnekit.app.runs",
    "dnekit.app_server": "dnekit.app.server",
    "dnekit.app_session": "dnekit.app.session",
    "dnekit.app_tables": "dnekit.app.tables",
    "dnekit.app_uploads": "dnekit.app.uploads",
    "dnekit.app_workers": "dnekit.app.workers",
    "dnekit.arc": "dnekit.metrics.arc",
    "dnekit.arguments": "dnekit.commands.arguments",
    "dnekit.ariadne": "dnekit.metrics.ariadne",
    "dnekit.batch": "dnekit.commands.batch",
    "dnekit.check": "dnekit.inspection.check",
    "dnekit.claims": "dnekit.study.claims",
    "dnekit.clean": "dnekit.mesh.clean",
    "dnekit.cli_app": "dnekit.commands.parser_app",
    "dnekit.cli_prep": "dnekit.commands.parser_prep",
    "dnekit.concave_hull": "dnekit.metrics.concave_hull",
    "dnekit.connectivity": "dnekit.mesh.connectivity",
    "dnekit.correspondence": "dnekit.prep.correspondence",
    "dnekit.diet": "dnekit.study.diet",
    "dnekit.distances": "dnekit.mesh.distances",
    "dnekit.dne": "dnekit.metrics.dne",
    "dnekit.eigen": "dnekit.numerics.eigen",
    "dnekit.energies": "dnekit.inspection.energies",
    "dnekit.engine_costs": "dnekit.metrics.engine_costs",
    "dnekit.experiments": "dnekit.study.experiments",
    "dnekit.fold_sweep": "dnekit.study.fold_sweep",
    "dnekit.formats": "dnekit.mesh.formats",
    "dnekit.formats.obj": "dnekit.mesh.formats.obj",
    "dnekit.formats.off": "dnekit.mesh.formats.off",
    "dnekit.formats.ply": "dnekit.mesh.formats.ply",
    "dnekit.formats.stl": "dnekit.mesh.formats.stl",
    "dnekit.gauss_transform": "dnekit.metrics.gauss_transform",
    "dnekit.geometry": "dnekit.mesh.geometry",
    "dnekit.jobs": "dnekit.study.jobs",
    "dnekit.layers": "dnekit.inspection.layers",
    "dnekit.libm": "dnekit.numerics.libm",
    "dnekit.linear": "dnekit.numerics.linear",
    "dnekit.maps": "dnekit.inspection.maps",
    "dnekit.opc": "dnekit.metrics.opc",
    "dnekit.options": "dnekit.commands.options",
    "dnekit.orient": "dnekit.mesh.orient",
    "dnekit.plots": "dnekit.study.plots",
    "dnekit.protocols": "dnekit.prep.protocols",
    "dnekit.relief": "dnekit.metrics.relief",
    "dnekit.repair": "dnekit.prep.repair",
    "dnekit.rfi": "dnekit.metrics.rfi",
    "dnekit.rstats": "dnekit.numerics.rstats",
    "dnekit.rvcg": "dnekit.mesh.rvcg",
    "dnekit.settings": "dnekit.study.settings",
    "dnekit.shapes": "dnekit.mesh.shapes",
    "dnekit.sheet": "dnekit.study.sheet",
    "dnekit.sheet_check": "dnekit.study.sheet_check",
    "dnekit.slope": "dnekit.metrics.slope",
    "dnekit.summary": "dnekit.study.summary",
    "dnekit.synthetic": "dnekit.study.synthetic",
    "dnekit.tables": "dnekit.study.tables",
    "dnekit.topology": "dnekit.mesh.topology",
    "dnekit.view": "dnekit.inspection.view",
}
QUIET = frozenset({"dnekit.experiments"})


class MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old path, and loads it as the module at its new one."""

    def __init__(self):
        self.real_specs = {}  # old path -> the spec of its module, while it is being loaded

    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        new = MOVED[spec.name]
        if spec.name not in QUIET:
            warnings.warn(
                f"{spec.name} has moved to {new}; import it from there (the old path "
                "will be removed in a later release)",
                DeprecationWarning,
                stacklevel=2,  # warnings skips importlib's own frames: the importer's line
            )
        module = importlib.import_module(new)
        self.real_specs[spec.name] = module.__spec__
        return module

    def exec_module(self, module):
        # Python gives the module the old path's spec on the way (named by the old path);
        # give its own back.
        module.__spec__ = self.real_specs.pop(module.__spec__.name)


def install() -> None:
    """Put the finder first on sys.meta_path (once): an old path inside a moved package
    (``dnekit.formats.ply``) would otherwise be found as a file in the new folder and run a
    second time, as another module."""
    if not any(isinstance(finder, MovedModules) for finder in sys.meta_path):
        sys.meta_path.insert(0, MovedModules())

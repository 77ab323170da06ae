"""What every workflow script shares: its plugins, its log file, its error message.

A script of workflow/scripts runs its body inside `workflow_job`: the modules listed in the
configuration's ``plugins`` are imported first (so a metric or experiment they register is
known to this job too), every message and warning goes to the rule's ``log:`` file as well
as to the terminal, and a `DnekitError` ends the job with one line that names it.
"""

from __future__ import annotations

import importlib
import logging
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

from ..errors import DnekitError, ParameterError

LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def load_plugins(modules: Sequence[str]) -> None:
    """Import each module (a metric or experiment it registers joins the registries);
    one that cannot be imported is an error that names it."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError as error:
            raise ParameterError(f"plugins: cannot import {name!r} ({error})") from None


@contextmanager
def workflow_job(smk, what: str) -> Iterator[logging.Logger]:
    """Run a workflow script's body (`smk` is Snakemake's `snakemake` object; `what` names
    the job in messages, e.g. ``specimen X, noise``)."""
    terminal = logging.StreamHandler(sys.stderr)
    terminal.setLevel(logging.WARNING)  # the log file has everything; errors end the
    terminal.addFilter(lambda record: record.levelno < logging.ERROR)  # job with one line
    handlers: list[logging.Handler] = [terminal]
    if len(smk.log):
        handlers.append(logging.FileHandler(smk.log[0], mode="w"))
    root = logging.getLogger()
    for handler in handlers:
        handler.setFormatter(logging.Formatter(LOG_FORMAT))
        root.addHandler(handler)
    root.setLevel(logging.INFO)
    logging.captureWarnings(True)
    logger = logging.getLogger(f"dnekit.{smk.rule}")
    try:
        load_plugins(smk.config.get("plugins", []))
        logger.info("%s: started", what)
        yield logger
        logger.info("%s: done", what)
    except DnekitError as error:
        logger.error("%s: %s", what, error)
        raise SystemExit(f"{what}: {error}") from None
    finally:
        logging.captureWarnings(False)
        for handler in handlers:
            root.removeHandler(handler)
            handler.close()

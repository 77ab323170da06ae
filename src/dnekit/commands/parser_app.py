"""The `dnekit app` command's arguments (its action: `dnekit.commands.actions.run_app`)."""

from __future__ import annotations

from pathlib import Path

from . import options


def app_command(commands, common) -> None:
    """app: the local web application."""
    app = commands.add_parser(
        "app",
        help="every metric, view and table in the browser (a local web application)",
        description="Start dnekit's app on this machine (127.0.0.1 only; nothing is asked of "
        "the internet) and open it in the browser: add meshes, choose metrics and a "
        "convention, measure, download the table, the run record and the settings.",
    )
    app.add_argument("--port", type=options.port, default=8765, help="default 8765")
    app.add_argument("--no-browser", action="store_true", help="do not open a browser")
    app.add_argument(
        "--settings",
        type=Path,
        default=None,
        help="the settings file (default ~/.config/dnekit/app-settings.json)",
    )
    app.add_argument(
        "--max-file-mb",
        type=options.positive_mb,
        default=None,
        help="the largest mesh file accepted, counted as it arrives (default: the settings', "
        "200 MB)",
    )
    app.add_argument(
        "--max-session-mb",
        type=options.positive_mb,
        default=None,
        help="the most one session (one tab) may hold on disk (default: the settings', 2000 MB)",
    )
    app.add_argument(
        "--workers",
        type=options.at_least_one,
        default=None,
        help="the most worker processes of every tab together (default: the cores)",
    )
    app.add_argument(
        "--token",
        default=None,
        help="a fixed secret for the app's address (16 to 128 letters, digits, - or _), for a "
        "bookmarked lab server; default: a new one at each start, or the settings' 'token'. "
        "Other users of the machine can read a command line: prefer the settings file",
    )
    app.set_defaults(action="run_app")

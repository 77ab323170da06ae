"""`dnekit app`: every metric of the registry in the browser, for those who do not program.

A local Shiny application (docs/app.md says why Shiny) that answers its own user only: it
listens on 127.0.0.1, and its guard (`dnekit.app.guard`) refuses every request whose Host,
Origin or secret is not this app's, before any session or file exists. It serves every asset
from the installed packages and asks nothing of the internet. Meshes come only as uploads the
server itself received (`dnekit.app.uploads`), named by the server; every heavy step (the check
of an added file, the measurement, the 3D view, the maps, the plot) runs in the app's worker
processes (`dnekit.app.workers`, `dnekit.app.jobs`), so every tab is answered at once while
they compute. The page itself is `dnekit.app.page`; what a session does, `dnekit.app.server`.
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from . import runs as app_runs
from .uploads import SessionUploads

ROOT_PREFIX = "dnekit-app-"
OWNER_FILE = "owner"  # in the app's temporary folder: the pid that made it


@dataclass
class AppContext:
    """What every session of one running app shares."""

    settings_file: Path
    max_file_mb: float | None  # --max-file-mb, else the settings'
    max_session_mb: float | None  # --max-session-mb, else the settings'
    root: Path  # the sessions' folders, served at /sessions
    workers: object  # dnekit.app.workers.Workers
    uploads: dict[str, SessionUploads] = field(default_factory=dict)  # by Shiny's session id

    def settings(self) -> app_runs.AppSettings:
        return app_runs.load_settings(self.settings_file)

    def file_limit_mb(self) -> float:
        return self.max_file_mb if self.max_file_mb is not None else self.settings().max_file_mb

    def session_limit_mb(self) -> float:
        chosen = self.max_session_mb
        return chosen if chosen is not None else self.settings().max_session_mb

    async def receive_upload(self, session_id: str, job_id: str, receive):
        """The guard's route for an upload's body: to the session's own manager."""
        uploads = self.uploads.get(session_id)
        if uploads is None:
            return 400, "no such session"
        return await uploads.receive(job_id, receive)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_roots(base: Path | None = None) -> list[Path]:
    """The temporary folders of apps that ended without removing them (killed, or the
    machine stopped): those of this user whose process is gone. Returns what was removed."""
    base = Path(base or tempfile.gettempdir())
    removed = []
    for folder in base.glob(ROOT_PREFIX + "*"):
        try:
            if folder.stat().st_uid != os.getuid() or folder.is_symlink():
                continue
            pid = int((folder / OWNER_FILE).read_text().strip())
        except (OSError, ValueError):
            continue
        if not _alive(pid):
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
    return removed


def make_root() -> Path:
    root = Path(tempfile.mkdtemp(prefix=ROOT_PREFIX))
    (root / OWNER_FILE).write_text(f"{os.getpid()}\n")
    return root


def make_app(
    settings_file: Path | None = None,
    max_file_mb: float | None = None,
    root: Path | None = None,
    workers=None,
    max_session_mb: float | None = None,
):
    """The Shiny application (without its guard) and the context its sessions share."""
    from shiny import App

    from .page import page
    from .server import server_for
    from .workers import Workers, default_limit

    settings_file = Path(settings_file or app_runs.default_settings_file())
    context = AppContext(
        settings_file,
        max_file_mb,
        max_session_mb,
        Path(root) if root is not None else make_root(),
        workers if workers is not None else Workers(default_limit()),
    )
    sessions = context.root / "sessions"
    sessions.mkdir(exist_ok=True)
    application = App(
        page(context.settings()), server_for(context), static_assets={"/sessions": sessions}
    )
    return application, context


def app_url(port: int, token: str) -> str:
    return f"http://127.0.0.1:{port}/?token={token}"


def serve(
    port: int,
    open_browser: bool,
    settings_file=None,
    max_file_mb=None,
    token: str | None = None,
    max_session_mb: float | None = None,
    max_workers: int | None = None,
) -> None:
    """Run the app on 127.0.0.1 only, behind its guard, until interrupted (SIGINT or
    SIGTERM): then its workers stop and its temporary folder is removed within a second or
    two. A folder left by an app that was killed is removed at the next start."""
    import warnings

    import shiny  # noqa: F401 (its import sets its warnings' filters, then ours)
    import uvicorn

    from .guard import Guard, checked_token, new_token

    # The page's download buttons are Shiny's classic pair (ui.download_button and
    # render.download), which still work: its notice is for programmers, not the user.
    warnings.filterwarnings("ignore", message="render.download is deprecated")
    from .workers import Workers, default_limit

    settings_file = Path(settings_file or app_runs.default_settings_file())
    _check_port_free(port)
    saved_token = app_runs.load_token(settings_file)
    token = checked_token(token, "--token") if token else saved_token or new_token()
    remove_stale_roots()
    root = make_root()
    # Everything this process and its workers write to a temporary folder lands in the
    # app's own (Shiny's upload folders included), so that one removal removes it all.
    os.environ["TMPDIR"] = str(root)
    tempfile.tempdir = str(root)
    workers = Workers(max_workers or default_limit())
    try:
        application, context = make_app(settings_file, max_file_mb, root, workers, max_session_mb)
        config = uvicorn.Config(
            Guard(application, port, token, context.receive_upload),
            host="127.0.0.1",
            port=port,
            log_level="warning",
            proxy_headers=False,
            server_header=False,
            timeout_graceful_shutdown=1,
            # Shiny's lifespan only runs its on_shutdown callbacks; serve cleans up itself.
            lifespan="off",
        )
        server = uvicorn.Server(config)
        url = app_url(port, token)

        def started() -> None:
            print(url, flush=True)
            print("dnekit app: open the address above; Ctrl-C stops the app", file=sys.stderr)
            if open_browser:
                import webbrowser

                webbrowser.open(url)

        _serve_until_stopped(server, started)
    finally:
        workers.stop()
        shutil.rmtree(root, ignore_errors=True)


def _check_port_free(port: int) -> None:
    """A port another program listens on is said at once, in dnekit's words."""
    import socket

    from ..errors import ParameterError

    with socket.socket() as probe:
        # As the server binds it: a port left in TIME_WAIT by the last app is free.
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as error:
            raise ParameterError(
                f"port {port} of 127.0.0.1 is in use ({error.strerror}): another app is "
                "running there, or choose another port with --port"
            ) from None


def _serve_until_stopped(server, started) -> None:
    """Serve; the address printed once the port is bound. A second signal ends at once."""
    import asyncio

    async def main():
        config = server.config
        if not config.loaded:
            config.load()
        server.lifespan = config.lifespan_class(config)
        await server.startup()
        if server.should_exit:  # the port could not be bound: uvicorn said why
            raise SystemExit(1)
        started()
        await server.main_loop()
        await server.shutdown()

    def stop(*_):
        if server.should_exit:
            server.force_exit = True
        server.should_exit = True

    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        asyncio.run(main())
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def run_app(args) -> int:
    """`dnekit app`: serve until stopped (the command line binds it; `dnekit.cli`)."""
    with warnings.catch_warnings():
        # The web server's libraries' own deprecations are not the user's business.
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.filterwarnings("ignore", message="render.download is deprecated")
        serve(
            args.port,
            not args.no_browser,
            args.settings,
            args.max_file_mb,
            token=args.token,
            max_session_mb=args.max_session_mb,
            max_workers=args.workers,
        )
    return 0

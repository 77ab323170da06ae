"""Who may talk to `dnekit app`: the browser tab of the user who started it, and no one else.

An ASGI layer in front of the Shiny application, as Jupyter's server guards a notebook: every
HTTP request and WebSocket is refused with 403, before Shiny sees it (so before any session
or file exists), unless

- its ``Host`` is ``127.0.0.1:PORT`` or ``localhost:PORT`` (a page of another site reached
  through DNS rebinding names its own host),
- its ``Origin``, where it has one, is this app's own (a page of another site that scripts a
  request or a WebSocket says where it comes from), and
- it carries the app's secret: in the address (``?token=``, which then becomes a cookie of
  this port and is taken out of the address by a redirect), in that cookie, or in an
  ``Authorization: token ...`` header. The cookie is HttpOnly and SameSite=Strict, so a page
  of another site can neither read it nor make the browser send it.

It also answers ``/favicon.ico`` and takes the uploads' bodies itself (`dnekit.app.uploads`),
so that a file's bytes are counted as they arrive.
"""

from __future__ import annotations

import hmac
import re
import secrets
from collections.abc import Awaitable, Callable
from urllib.parse import parse_qsl, quote, urlencode

TOKEN_PATTERN = re.compile(r"[A-Za-z0-9_\-]{16,128}")
TEXT = [(b"content-type", b"text/plain; charset=utf-8")]
UPLOAD_PATH = re.compile(r"/session/([0-9a-fA-F]+)/upload/([0-9a-fA-F]+)")
# The app's icon: a molar's crown, two cusps over two roots, in the views' red.
ICON = (
    b'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 64 64">'
    b'<path d="M8 20c0-10 8-14 14-12 5 2 7 4 10 4s5-2 10-4c6-2 14 2 14 12 0 8-3 12-5 18'
    b'-2 7-3 20-8 20-4 0-4-14-11-14s-7 14-11 14c-5 0-6-13-8-20-2-6-5-10-5-18z" '
    b'fill="#c0392b"/></svg>'
)


def new_token() -> str:
    """A secret for one start of the app: 256 random bits, safe in an address."""
    return secrets.token_urlsafe(32)


def checked_token(token: str, where: str) -> str:
    """A fixed secret given by `--token` or the settings: 16 to 128 letters, digits, `-`
    or `_` (it goes into an address and a cookie unquoted)."""
    if not isinstance(token, str) or not TOKEN_PATTERN.fullmatch(token):
        from ..errors import ParameterError

        raise ParameterError(
            f"{where}: the app's token must be 16 to 128 letters, digits, '-' or '_'"
        )
    return token


def cookie_name(port: int) -> str:
    # Cookies are kept by host, not by port: each app's name of its own.
    return f"dnekit-app-{port}"


async def _answer(send, status: int, body: bytes, headers: list[tuple[bytes, bytes]] = ()):
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-length", str(len(body)).encode()),
                (b"cache-control", b"no-store"),
                *headers,
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})


# The uploads' receiver: (Shiny's session id, the upload's job id, the ASGI receive) to the
# answer's status and text, or None when the client went away.
UploadReceiver = Callable[[str, str, Callable], Awaitable[tuple[int, str] | None]]


class Guard:
    """The ASGI application that lets only this app's own tab through to `app`."""

    def __init__(self, app, port: int, token: str, uploads: UploadReceiver | None = None):
        self.app, self.port, self.token = app, port, token
        self.uploads = uploads
        self.hosts = {f"127.0.0.1:{port}", f"localhost:{port}"}
        self.origins = {f"http://{host}" for host in self.hosts}
        self.cookie = cookie_name(port)

    def refusal(self, headers: dict[str, str], query: dict[str, str]) -> str | None:
        """Why this request is refused, or None."""
        if headers.get("host", "").lower() not in self.hosts:
            return "not addressed to this app (its Host header)"
        origin = headers.get("origin")
        if origin is not None and origin.lower() not in self.origins:
            return "sent by a page of another site (its Origin header)"
        offered = [query.get("token", ""), self._cookie(headers), self._authorization(headers)]
        if not any(hmac.compare_digest(o.encode(), self.token.encode()) for o in offered if o):
            return "without the app's secret: open the address that `dnekit app` printed"
        return None

    def _cookie(self, headers: dict[str, str]) -> str:
        for part in headers.get("cookie", "").split(";"):
            name, _, value = part.strip().partition("=")
            if name == self.cookie:
                return value
        return ""

    @staticmethod
    def _authorization(headers: dict[str, str]) -> str:
        kind, _, value = headers.get("authorization", "").partition(" ")
        return value.strip() if kind.lower() == "token" else ""

    async def __call__(self, scope, receive, send):
        kind = scope["type"]
        if kind not in ("http", "websocket"):  # lifespan
            return await self.app(scope, receive, send)
        headers: dict[str, str] = {}
        for name, value in scope.get("headers", []):
            # A header given twice is refused as a whole: no way to smuggle a second Host.
            key = name.decode("latin-1").lower()
            headers[key] = value.decode("latin-1") if key not in headers else "\0"
        query = dict(parse_qsl(scope.get("query_string", b"").decode("latin-1")))
        reason = self.refusal(headers, query)
        if reason is not None:
            if kind == "websocket":
                # Closed before it is accepted: the server answers the handshake with 403.
                return await send({"type": "websocket.close", "code": 1008})
            return await _answer(send, 403, f"dnekit app: refused, {reason}.\n".encode(), TEXT)
        if kind == "http" and "token" in query and scope["method"] == "GET":
            return await self._keep_secret(scope, query, send)
        path = scope.get("path", "")
        if kind == "http" and path == "/favicon.ico":
            return await _answer(send, 200, ICON, [(b"content-type", b"image/svg+xml")])
        upload = UPLOAD_PATH.fullmatch(path) if kind == "http" else None
        if upload is not None and scope["method"] == "POST" and self.uploads is not None:
            answer = await self.uploads(upload.group(1), upload.group(2), receive)
            if answer is not None:
                status, text = answer
                await _answer(send, status, text.encode(), TEXT)
            return None
        return await self.app(scope, receive, send)

    async def _keep_secret(self, scope, query: dict[str, str], send):
        """The secret of the address kept in a cookie of this port, and taken out of the
        address (and so of the history and of what is shared on screen)."""
        rest = urlencode({k: v for k, v in query.items() if k != "token"})
        location = quote(scope.get("path", "/")) + (f"?{rest}" if rest else "")
        cookie = f"{self.cookie}={self.token}; Path=/; HttpOnly; SameSite=Strict"
        await _answer(
            send,
            302,
            b"",
            [(b"location", location.encode()), (b"set-cookie", cookie.encode())],
        )

"""A raw client of Shiny's protocol, as an attacker or a script would speak it to `dnekit
app`: a WebSocket with any Origin, Host and headers, input values of its own making (a forged
``datapath``, a select's value never offered), and uploads whose declared sizes lie."""

from __future__ import annotations

import http.client
import json
import time
from pathlib import Path

from websockets.sync.client import connect

OUTPUTS = (
    "files",
    "message",
    "progress",
    "results",
    "failures",
    "look_progress",
    "view",
    "map_image",
    "thickness_progress",
    "thickness",
)


class ShinyClient:
    """One session of the app at 127.0.0.1:`port`, with the token (or none)."""

    def __init__(self, port: int, token: str | None, origin: str | None = "", host=None):
        self.port, self.token = port, token
        import socket

        headers = {"Authorization": f"token {token}"} if token else {}
        # A foreign Host as DNS rebinding gives it: the page's own name, our address.
        where = host or f"127.0.0.1:{port}"
        self.socket = connect(
            f"ws://{where}/websocket/",
            sock=socket.create_connection(("127.0.0.1", port), timeout=10),
            additional_headers=headers,
            origin=f"http://127.0.0.1:{port}" if origin == "" else origin,
            open_timeout=10,
            legacy=True,  # a connection kept open across calls, closed by close()
            ping_interval=None,  # the server's own answers are timed, not the client's pings
        )
        self.session_id = json.loads(self.socket.recv(timeout=10))["config"]["sessionId"]
        self.values: dict = {}
        self.responses: dict = {}
        self.last_input_messages: list = []
        self.tag = 100
        hidden = {f".clientdata_output_{name}_hidden": False for name in OUTPUTS}
        self.send({"method": "init", "data": hidden})

    def send(self, message: dict) -> None:
        self.socket.send(json.dumps(message))

    def pump(self, seconds: float, until=None) -> None:
        """Read what the server sends for `seconds`, or until `until(self)` holds."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            if until is not None and until(self):
                return
            try:
                message = json.loads(self.socket.recv(timeout=left))
            except TimeoutError:
                return
            self.received = getattr(self, "received", 0) + 1
            self.values.update(message.get("values") or {})
            if message.get("inputMessages"):
                self.last_input_messages = message["inputMessages"]
            if "response" in message:
                self.responses[message["response"]["tag"]] = message["response"]

    def wait_for(self, predicate, timeout: float = 60.0, what: str = "") -> None:
        self.pump(timeout, until=predicate)
        assert predicate(self), f"timed out waiting for {what}: {self.values}"

    def update(self, **inputs) -> None:
        self.send({"method": "update", "data": inputs})

    def click(self, button: str) -> None:
        self.clicks = getattr(self, "clicks", 0) + 1
        self.update(**{f"{button}:shiny.action": self.clicks})

    def call(self, method: str, *args) -> dict:
        self.tag += 1
        tag = self.tag
        self.send({"method": method, "args": list(args), "tag": tag})
        self.wait_for(lambda c: tag in c.responses, 20, f"the answer to {method}")
        return self.responses.pop(tag)

    def post(self, path: str, body: bytes, length: int | None = None) -> tuple[int, str]:
        """A POST of `body` (declared as `length` bytes, or sent chunked when None)."""
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        headers = {
            "Authorization": f"token {self.token}",
            "Content-Type": "application/octet-stream",
        }
        try:
            if length is None:
                connection.request(
                    "POST", path, body=iter([body]), headers=headers, encode_chunked=True
                )
            else:
                connection.request(
                    "POST", path, body=body, headers={**headers, "Content-Length": str(length)}
                )
            answer = connection.getresponse()
            return answer.status, answer.read().decode()
        except (ConnectionError, http.client.HTTPException) as error:
            return 0, str(error)
        finally:
            connection.close()

    def upload(self, input_id: str, files: list[tuple[str, bytes, int]], chunked=False) -> list:
        """Upload (name, bytes, declared size) as the page does: uploadInit, one POST a
        file, uploadEnd. The POSTs' (status, text); uploadEnd is sent only if all took."""
        infos = [{"name": name, "size": size, "type": ""} for name, _, size in files]
        answer = self.call("uploadInit", infos)
        assert "value" in answer, answer
        job = answer["value"]
        answers = []
        for _, body, _ in files:
            answers.append(self.post("/" + job["uploadUrl"], body, None if chunked else len(body)))
            if answers[-1][0] != 200:
                return answers
        self.call("uploadEnd", job["jobId"], input_id)
        return answers

    def download(self, output: str) -> tuple[int, dict, bytes]:
        """A download button's file: (status, headers, bytes)."""
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        path = f"/session/{self.session_id}/download/{output}?w="
        connection.request("GET", path, headers={"Authorization": f"token {self.token}"})
        answer = connection.getresponse()
        body = answer.read()
        connection.close()
        return answer.status, dict(answer.getheaders()), body

    def table(self, output: str) -> list[dict]:
        """A data grid's rows as {column: cell}."""
        payload = (self.values.get(output) or {}).get("payload") or {}
        columns = payload.get("columns", [])
        return [dict(zip(columns, row, strict=True)) for row in payload.get("data", [])]

    def text(self, output: str) -> str:
        value = self.values.get(output)
        return value.get("html", "") if isinstance(value, dict) else str(value or "")

    def close(self) -> None:
        self.socket.close()


def page_inputs(**chosen) -> dict:
    """Every input of the page as a browser sends it, DNE alone chosen."""
    from dnekit.app.page import families, family_id

    inputs = {family_id(f): (["dne"] if "dne" in names else []) for f, names in families().items()}
    inputs.update(
        convention="molar",
        bandwidths="0.08",
        distance="geodesic",
        orient="none",
        prepare="none",
        prepare_faces=10000,
        smooth_method="hc_laplacian",
        smooth_iterations=3,
        cut_plane="z=0",
        cut_keep="above",
        crop_by="elevation",
        crop_keep="above",
        crop_threshold=0,
        thickness_method="closest",
        digits=6,
        long_columns=False,
        map_layer="dne",
        look_file="",
    )
    return {**inputs, **chosen}


def wavy_surface(path: Path, n: int) -> Path:
    """An open wavy sheet of (n + 1)^2 vertices and 2 n^2 faces, as a binary PLY."""
    import numpy as np

    from dnekit.mesh.core import Mesh
    from dnekit.mesh.formats import save_ply
    from dnekit.mesh.shapes import grid

    vertices, faces = grid(n, 10.0)
    vertices = np.array(vertices, dtype=float)
    vertices[:, 2] = 0.8 * np.sin(0.9 * vertices[:, 0]) * np.cos(0.7 * vertices[:, 1])
    save_ply(path, Mesh(vertices, faces))
    return path

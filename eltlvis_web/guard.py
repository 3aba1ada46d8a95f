"""What the server lets in from the network (docs/security.md).

A web page on another site, open in the same browser, can open a websocket to
``ws://127.0.0.1:8080``; a client can send any message viser's protocol can carry. The guard
admits a connection only from the server's own page (its ``Origin`` names the address the
browser connected to, and on a loopback bind that address is a loopback name, which also
defeats DNS rebinding) and, when the server listens beyond loopback, only with the secret
token of the printed URL, as notebook servers do; a handshake it cannot read is refused too (a
connect check that raised left viser's state for the connection behind). It refuses an upload
as soon as its declared size or the bytes received pass the limit (freeing what was buffered),
or when all clients' unfinished uploads already hold too much, and it drops panel
values the panel itself could not send: a string or NaN where a number belongs, a number
outside the widget's range, an option the dropdown does not offer, a click on a disabled
button, any property other than the value.

viser 1.1.1 has no hook for any of this. The guard uses two seams of its websocket server:
a connect callback, which viser awaits before it reads the connection's first message, and a
wrapper round the server's message dispatch. Both are private: viser's version is pinned.

>>> origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080", loopback=True)
True
>>> origin_allowed("http://evil.example", "127.0.0.1:8080", loopback=True)
False
>>> origin_allowed(None, "evil.example:8080", loopback=True)
False
>>> token_in("/?token=abc")
'abc'
"""

from __future__ import annotations

import dataclasses
import hmac
import ipaddress
import logging
import math
import secrets
import threading
from typing import Any, Callable
from urllib.parse import parse_qs, quote, urlsplit

import viser
import viser._messages as m

from eltlvis_web.session.intents import MAX_TEXT

MAX_UPLOAD_BYTES = 20 * 1024 * 1024
"""An upload (declared or received) above this size is refused while it streams; one client has
at most this much in flight."""
MAX_STREAMING_BYTES = 3 * MAX_UPLOAD_BYTES
"""What all unfinished uploads of all clients together may declare: the most their buffered
parts hold (a part beyond what its upload declared is refused)."""
MAX_STREAMING = 16
"""How many uploads may be unfinished at a time, over all clients (each keeps a buffer in viser
until its last part)."""
MAX_MESSAGE_BYTES = 2 * 1024 * 1024
"""The largest websocket message a browser needs to send (viser uploads in 512 KiB parts)."""
MAX_COORDINATE = 1e9
"""The largest magnitude of a number in a pointer or camera message (metres)."""
LOOPBACK_NAMES = frozenset({"localhost", "127.0.0.1", "::1"})


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or a name to listen on, or a Host header's name) is loopback.

    >>> is_loopback("127.0.0.1"), is_loopback("0.0.0.0"), is_loopback("localhost")
    (True, False, True)
    """
    host = host.strip("[]").lower()
    if host in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _hostname(netloc: str) -> str:
    try:
        return (urlsplit("//" + netloc).hostname or "").lower()
    except ValueError:
        return ""


def origin_allowed(origin: str | None, host: str | None, loopback: bool) -> bool:
    """Whether a websocket handshake with these ``Origin`` and ``Host`` headers comes from the
    server's own page. A browser always sends ``Origin``; a client without one is not a web page
    (a script on this machine, a test). On a loopback bind the Host must be a loopback name, so a
    page whose name was re-pointed at 127.0.0.1 (DNS rebinding) is refused too."""
    if not host or (loopback and not is_loopback(_hostname(host))):
        return False
    if origin is None:
        return True
    try:
        parts = urlsplit(origin)
    except ValueError:
        return False
    return parts.scheme in ("http", "https") and parts.netloc.lower() == host.lower()


def token_in(path: str) -> str | None:
    """The ``token`` query parameter of a request path, if there is one (a raw byte the request
    line carried, which the websocket library keeps as a lone surrogate, stays in it as such)."""
    try:
        values = parse_qs(urlsplit(path).query).get("token")
    except ValueError:
        return None
    return values[0] if values else None


def page_url(host: str, port: int, token: str | None) -> str:
    """The URL to open: with a token, the page's websocket parameter carries it (viser's page
    connects to the address in ``?websocket=``, query included).

    >>> page_url("127.0.0.1", 8080, None)
    'http://127.0.0.1:8080/'
    >>> page_url("lab-pc", 8080, "s3cret")
    'http://lab-pc:8080/?websocket=ws%3A//lab-pc%3A8080/%3Ftoken%3Ds3cret'
    """
    name = f"[{host}]" if ":" in host else host
    base = f"http://{name}:{port}/"
    if token is None:
        return base
    return base + "?websocket=" + quote(f"ws://{name}:{port}/?token={token}")


def refusal(headers: Any, path: str, loopback: bool, token: str | None) -> str:
    """Why a websocket handshake is refused ("" when it is admitted)."""
    origins, hosts = headers.get_all("Origin"), headers.get_all("Host")
    if len(origins) > 1 or len(hosts) != 1:
        return "more than one Origin or not one Host"
    origin = origins[0] if origins else None
    if not origin_allowed(origin, hosts[0], loopback):
        return f"origin {origin!r} is not this server's page"
    if token is not None and not hmac.compare_digest(_raw(token_in(path) or ""), _raw(token)):
        return "missing or wrong token"
    return ""


def _raw(text: str) -> bytes:
    """``text`` as bytes, whatever it holds: websockets decodes a request's path with
    ``surrogateescape``, so a raw ``0xff`` byte is a lone surrogate, which plain UTF-8 refuses.

    >>> _raw("/?token=\\udcff")
    b'/?token=\\xed\\xb3\\xbf'
    """
    return text.encode("utf-8", "surrogatepass")


def _number(value: Any) -> float | None:
    """``value`` as a finite float, or None when it is not a finite number (bools are not)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


def value_refusal(state: Any, updates: Any) -> str:
    """Why a browser's update of a panel widget is refused ("" when it is one the panel could
    send): only its value, of the widget's type, inside the widget's range and options, and not
    on a disabled widget.

    >>> from types import SimpleNamespace as NS
    >>> spacing = NS(value=0.5, is_button=False, props=NS(min=0.05, max=50.0, disabled=False))
    >>> value_refusal(spacing, {"value": 0.001})
    'value 0.001 is below the minimum 0.05'
    >>> value_refusal(spacing, {"value": "abc"})
    "value 'abc' is not a number"
    >>> value_refusal(spacing, {"value": 2.0})
    ''
    """
    props = state.props
    if not isinstance(updates, dict) or set(updates) != {"value"}:
        return "a browser may change only a widget's value"
    if getattr(props, "disabled", False):
        return "the widget is disabled"
    value, current = updates["value"], state.value
    if state.is_button or isinstance(current, bool):
        return "" if isinstance(value, bool) or (isinstance(value, str) and value in getattr(props, "options", ())) \
            else f"value {value!r} is not a click"
    if isinstance(current, (int, float)):
        number = _number(value)
        if number is None:
            return f"value {value!r} is not a number"
        low, high = getattr(props, "min", None), getattr(props, "max", None)
        if low is not None and number < low:
            return f"value {value!r} is below the minimum {low}"
        if high is not None and number > high:
            return f"value {value!r} is above the maximum {high}"
        return ""
    if isinstance(current, str):
        if not isinstance(value, str) or len(value) > MAX_TEXT:
            return f"value is not a text of at most {MAX_TEXT} characters"
        options = getattr(props, "options", None)
        if options is not None and value not in options:
            return f"value {value!r} is not one of the options"
        return ""
    if isinstance(current, tuple):
        if not isinstance(value, (list, tuple)) or len(value) != len(current) or any(_number(v) is None for v in value):
            return f"value is not {len(current)} finite numbers"
        return ""
    return "this widget's value is not set by a browser"


def numbers_refusal(message: Any, depth: int = 0) -> str:
    """Why a pointer, drag or camera message is refused: a number in it that is not finite or
    is larger than :data:`MAX_COORDINATE` ("" when every number is fine)."""
    if depth > 4:
        return ""
    items = [getattr(message, f.name) for f in dataclasses.fields(message)] if dataclasses.is_dataclass(message) else \
        list(message) if isinstance(message, (list, tuple)) else [message]
    for item in items:
        if isinstance(item, (list, tuple)) or dataclasses.is_dataclass(item):
            why = numbers_refusal(item, depth + 1)
            if why:
                return why
        elif isinstance(item, (int, float)) and not isinstance(item, bool):
            number = _number(item)
            if number is None or abs(number) > MAX_COORDINATE:
                return f"number {str(item)[:20]} is out of range"
    return ""


POINTER_MESSAGES = (m.ScenePointerMessage, m.SceneNodeClickMessage, m.SceneNodeDragMessage, m.ViewerCameraMessage)


class _Quiet(logging.Filter):
    """A client that sends a frame viser cannot decode ends its own connection; log one line, not
    a traceback."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info and record.getMessage() == "connection handler failed":
            exc = record.exc_info[1]
            record.msg, record.args, record.exc_info, record.exc_text = (
                "connection closed: undecodable message (%s)", (type(exc).__name__,), None, None)
            record.levelno, record.levelname = logging.WARNING, "WARNING"
        return True


class ServerGuard:
    """Installs the checks on ``server``; ``token`` (None on a loopback bind) is the secret the
    page's websocket URL must carry; ``tell(client_id, title, body)`` shows a refused upload (by
    default a red notification to that browser; the interface writes it in its panel)."""

    def __init__(self, server: viser.ViserServer, host: str, token: str | None = None,
                 max_upload: int = MAX_UPLOAD_BYTES, tell: Callable[[int, str, str], None] | None = None) -> None:
        self.server = server
        self.tell = tell
        self.loopback = is_loopback(host)
        self.token = token
        self.max_upload = max_upload
        self.refused: set[int] = set()
        """Connections that were refused (their messages are dropped until they close)."""
        self.rejected: list[str] = []
        """Why each refused message or connection was refused, latest last (at most 100)."""
        self._uploads: dict[str, list[int]] = {}
        """Uploads streaming in, by transfer id: [client id, declared size, bytes received]."""
        self._lock = threading.Lock()
        ws = server._websock_server
        self._dispatch = ws._handle_incoming_message
        ws._handle_incoming_message = self._handle
        ws.on_client_connect(self._admit)
        ws.on_client_disconnect(self._forget)
        server_log = logging.getLogger("websockets.server")
        if not any(isinstance(f, _Quiet) for f in server_log.filters):
            server_log.addFilter(_Quiet())

    @staticmethod
    def new_token(host: str) -> str | None:
        """A fresh secret for a bind beyond loopback (None on loopback)."""
        return None if is_loopback(host) else secrets.token_urlsafe(24)

    def _note(self, why: str) -> None:
        self.rejected = [*self.rejected[-99:], why]

    async def _admit(self, conn: Any) -> None:
        connection = self.server._websock_server._live_connections.get(conn.client_id)
        if connection is None:
            return
        connection.protocol.max_message_size = MAX_MESSAGE_BYTES
        request = connection.request
        try:
            why = refusal(request.headers, request.path, self.loopback, self.token) if request is not None else "no handshake"
        except Exception as exc:  # a connect callback that raises leaks viser's state for the connection
            why = f"unreadable handshake ({type(exc).__name__})"
        client_dispatch = conn._handle_incoming_message

        async def handle(client_id: int, message: Any) -> None:
            if client_id in self.refused or (isinstance(message, POINTER_MESSAGES) and numbers_refusal(message)):
                return
            await client_dispatch(client_id, message)

        conn._handle_incoming_message = handle
        if why:
            self.refused.add(conn.client_id)
            self._note(why)
            await connection.close(1008, why[:120])

    async def _forget(self, conn: Any) -> None:
        """A connection closed: forget it, and free its unfinished uploads' parts (viser frees
        them only for a client that sent its camera first)."""
        self.refused.discard(conn.client_id)
        with self._lock:
            for uuid in [u for u, (owner, _, _) in self._uploads.items() if owner == conn.client_id]:
                del self._uploads[uuid]
                self.server.gui._current_file_upload_states.pop(uuid, None)

    def _tell(self, client_id: int, title: str, body: str) -> None:
        self._note(f"{title}: {body}")
        if self.tell is not None:
            self.tell(client_id, title, body)
            return
        client = self.server.get_clients().get(client_id)
        if client is not None:
            client.add_notification(title, body, color="red", auto_close_seconds=10)

    async def _handle(self, client_id: int, message: Any) -> None:
        if client_id in self.refused:
            return
        why = ""
        if isinstance(message, m.FileTransferStartUpload):
            why = self._start_upload(client_id, message)
        elif isinstance(message, m.FileTransferPart):
            why = self._upload_part(client_id, message)
        elif isinstance(message, m.GuiUpdateMessage):
            handle = self.server.gui._gui_input_handle_from_uuid.get(message.uuid)
            if handle is not None:
                why = value_refusal(handle._impl, message.updates)
                if why:
                    why = f"{handle._impl.props.label}: {why}"
        elif isinstance(message, POINTER_MESSAGES):
            why = numbers_refusal(message)
        if why:
            self._note(why)
            return
        await self._dispatch(client_id, message)
        if isinstance(message, (m.FileTransferStartUpload, m.FileTransferPart)):
            with self._lock:
                if message.transfer_uuid not in self.server.gui._current_file_upload_states:
                    self._uploads.pop(message.transfer_uuid, None)  # complete

    def _start_upload(self, client_id: int, message: Any) -> str:
        size, parts, name = message.size_bytes, message.part_count, message.filename
        if not (isinstance(size, int) and isinstance(parts, int) and isinstance(name, str)
                and isinstance(message.transfer_uuid, str)) or size < 0 or parts < 0 or parts > size + 1:
            self._tell(client_id, "Upload refused", "the browser sent a malformed upload")
            return "upload: malformed start"
        with self._lock:
            if message.transfer_uuid in self._uploads:
                return "upload: a second start of one transfer"
            mine = sum(declared for owner, declared, _ in self._uploads.values() if owner == client_id)
            everyone = sum(declared for _, declared, _ in self._uploads.values())
            if size + mine > self.max_upload:
                self._tell(client_id, "Upload refused", f"{name[:80]} is {size / 2**20:.1f} MB; maps up to "
                           f"{self.max_upload // 2**20} MB are accepted")
                return f"upload {name[:80]!r}: declared {size} bytes"
            if size + everyone > MAX_STREAMING_BYTES or len(self._uploads) >= MAX_STREAMING:
                self._tell(client_id, "Upload refused", f"{name[:80]}: the server is receiving other uploads "
                           f"({len(self._uploads)}, {everyone / 2**20:.1f} MB); try again when they are done")
                return f"upload {name[:80]!r}: {len(self._uploads)} uploads, {everyone} bytes in flight"
            self._uploads[message.transfer_uuid] = [client_id, size, 0]
        return ""

    def _upload_part(self, client_id: int, message: Any) -> str:
        with self._lock:
            upload = self._uploads.get(message.transfer_uuid)
            if upload is None or upload[0] != client_id:
                return "upload part of no upload"
            content = message.content
            upload[2] += len(content) if isinstance(content, bytes) else self.max_upload + 1
            if upload[2] <= min(upload[1], self.max_upload):
                return ""
            del self._uploads[message.transfer_uuid]
            state = self.server.gui._current_file_upload_states.pop(message.transfer_uuid, None)
        name = state["filename"] if state is not None else "the upload"
        self._tell(client_id, "Upload refused", f"{name[:80]} sent more than it declared or more than "
                   f"{self.max_upload // 2**20} MB")
        return f"upload {name[:80]!r}: over its size"

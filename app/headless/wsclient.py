"""A headless stand-in for a browser: speaks viser's websocket protocol, keeps the GUI state the
server sends, answers localStorage reads, and moves sliders. For the integration tests and the
server-side benchmark — a real student uses Chromium.

    with LabClient(url) as c:
        c.wait_status(1)                   # "Status: up to date · run 1"
        c.set_slider("K_p", 30.0)          # by label prefix
        c.wait_status(2)

Frames from the server: [u64 msgpack size][u64 zstd size][zstd(msgpack {"messages": …})][binary
buffers]. Frames to the server: msgpack of one message dict (with its "type").
"""
from __future__ import annotations

import re
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import msgspec.json
import msgspec.msgpack
import viser
import zstandard
from websockets.sync.client import connect

STATUS_RE = re.compile(r"Status:\s*up to date\s*·\s*run\s*(\d+)")


@dataclass
class Element:
    uuid: str
    type: str
    props: dict
    value: Any = None
    container: str = ""


@dataclass
class ClientState:
    elements: dict[str, Element] = field(default_factory=dict)
    notifications: list[dict] = field(default_factory=list)
    storage: dict[str, str] = field(default_factory=dict)
    poses: list[tuple[float, str]] = field(default_factory=list)     # (arrival time, node name)
    messages: int = 0


class LabClient:
    def __init__(self, url: str, storage: dict[str, str] | None = None, width: int = 1280, height: int = 800,
                 timeout: float = 10.0, join_code: str | None = None):
        """join_code: sent as the cookie a browser gets once it brought the class's code
        (app.ui.join); a server that asks one refuses the handshake without it."""
        ws_url = url.replace("http://", "ws://").replace("https://", "wss://")
        headers = None if join_code is None else {"Cookie": f"armlab_join={join_code}"}
        self.state = ClientState(storage=dict(storage or {}))
        self._cond = threading.Condition()
        self._dctx = zstandard.ZstdDecompressor()
        self.ws = connect(ws_url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None,
                          open_timeout=timeout, compression=None, additional_headers=headers)
        self._closed = False
        self._reader = threading.Thread(target=self._read, daemon=True, name="labclient-reader")
        self._reader.start()
        # viser counts a client as connected once it sent its first camera message
        self.send({"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0), "position": (3.0, 3.0, 3.0),
                   "fov": 1.309, "near": 0.01, "far": 1000.0, "image_height": height, "image_width": width,
                   "look_at": (0.0, 0.0, 0.0), "up_direction": (0.0, 0.0, 1.0)})

    # --- wire ------------------------------------------------------------------------------------
    def send(self, message: dict) -> None:
        self.ws.send(msgspec.msgpack.encode(message))

    def _read(self) -> None:
        try:
            for frame in self.ws:
                if not isinstance(frame, bytes) or len(frame) < 16:
                    continue
                size = int.from_bytes(frame[0:8], "little")
                zsize = int.from_bytes(frame[8:16], "little")
                inner = msgspec.msgpack.decode(self._dctx.decompress(frame[16:16 + zsize], max_output_size=size))
                with self._cond:
                    for m in inner["messages"]:
                        self._handle(m)
                    self._cond.notify_all()
        except Exception:
            pass
        finally:
            with self._cond:
                self._closed = True
                self._cond.notify_all()

    def _handle(self, m: dict) -> None:
        s = self.state
        s.messages += 1
        kind = m.get("type", "")
        if kind == "GuiComponentMessage" or (kind.startswith("Gui") and kind.endswith("Message")
                                              and "props" in m and "uuid" in m and "container_uuid" in m):
            s.elements[m["uuid"]] = Element(m["uuid"], kind, dict(m.get("props") or {}), m.get("value"),
                                            m.get("container_uuid", ""))
        elif kind == "GuiUpdateMessage":
            el = s.elements.get(m["uuid"])
            if el is not None:
                for k, v in m["updates"].items():
                    if k == "value":
                        el.value = v
                    else:
                        el.props[k] = v
        elif kind == "GuiRemoveMessage":
            s.elements.pop(m["uuid"], None)
        elif kind in ("NotificationShowMessage", "NotificationUpdateMessage"):
            s.notifications.append(dict(m["props"]))
        elif kind == "LocalStorageSetItemMessage":
            s.storage[m["key"]] = m["value"]
        elif kind == "LocalStorageGetItemRequestMessage":
            self.send({"type": "LocalStorageGetItemResponseMessage", "value": s.storage.get(m["key"]),
                       "error": None, "request_uuid": m["request_uuid"]})
        elif kind in ("SetPositionMessage", "SetOrientationMessage"):
            s.poses.append((time.monotonic(), m["name"]))

    def close(self) -> None:
        self.ws.close()
        self._reader.join(5)

    def __enter__(self) -> "LabClient":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- reading the page --------------------------------------------------------------------------
    def wait(self, predicate: Callable[[ClientState], Any], timeout: float = 30.0, what: str = "") -> Any:
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                out = predicate(self.state)
                if out:
                    return out
                left = deadline - time.monotonic()
                if left <= 0 or self._closed:
                    raise TimeoutError(f"waited {timeout:g} s for {what or predicate}; status: {self.status()!r}")
                self._cond.wait(min(left, 0.5))

    def markdowns(self) -> list[str]:
        return [e.props.get("_markdown", "") for e in list(self.state.elements.values())
                if "_markdown" in e.props]

    def status(self) -> str | None:
        return next((t for t in self.markdowns() if t.startswith("Status:")), None)

    def run(self) -> int | None:
        m = STATUS_RE.search(self.status() or "")
        return int(m.group(1)) if m else None

    def wait_status(self, run: int, timeout: float = 30.0) -> int:
        """Wait for "up to date · run N" with N ≥ run; returns N."""
        return self.wait(lambda s: (self.run() or 0) >= run and self.run(), timeout, f"run ≥ {run}")

    def find(self, label: str, kind: str = "") -> Element:
        """The input element whose label starts with `label` (and whose type contains kind)."""
        for e in list(self.state.elements.values()):
            if str(e.props.get("label", "")).startswith(label) and kind in e.type:
                return e
        raise LookupError(f"no element labelled {label!r}")

    def plots(self) -> dict[str, str]:
        """Plotly JSON of every chart, by its figure title."""
        out = {}
        for e in list(self.state.elements.values()):
            j = e.props.get("_plotly_json_str")
            if j:
                d = msgspec.json.decode(j)
                out[d.get("layout", {}).get("title", {}).get("text", e.uuid)] = d
        return out

    # --- acting --------------------------------------------------------------------------------
    def set_value(self, element: Element, value: Any) -> None:
        self.send({"type": "GuiUpdateMessage", "uuid": element.uuid, "updates": {"value": value}})

    def set_slider(self, label: str, value: float) -> None:
        self.set_value(self.find(label, "Slider"), float(value))

    def click(self, label_or_option: str) -> None:
        """Click a button, or the option of a button group."""
        for e in list(self.state.elements.values()):
            if "Button" in e.type and label_or_option in e.props.get("options", ()):
                return self.set_value(e, label_or_option)
        self.set_value(self.find(label_or_option, "Button"), True)

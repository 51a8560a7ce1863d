"""A page loaded in headless Chromium (Debian's ``chromium``, installed by scripts/bootstrap.sh), driven by
the DevTools protocol over a websocket to the page's own target: what it logged, what it fetched, a
screenshot, and what hovering points shows.

:func:`load_page` starts Chromium on ``about:blank`` (software WebGL: SwiftShader), turns the console, log
and network events on, opens the page, waits for ``document.body.dataset.state`` to leave ``"loading"``,
optionally moves the mouse to points the page names, and takes a screenshot; then stops Chromium (its
process group: the browser and its helpers).
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

#: where Debian's package puts it (``apt-get install chromium``); ``$FURNISH_CHROMIUM`` names another
CHROMIUM = os.environ.get("FURNISH_CHROMIUM", "/usr/bin/chromium")

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--no-default-browser-check",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-extensions",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--mute-audio", "--hide-scrollbars",
         "--remote-debugging-port=0", "--remote-allow-origins=*"]


def chromium() -> str:
    """The Chromium executable, or an AssertionError saying how to install it."""
    path = CHROMIUM if os.path.isfile(CHROMIUM) else shutil.which("chromium")
    assert path, (f"headless Chromium is needed to test the HTML page and was not found at {CHROMIUM}; "
                  "install it with scripts/bootstrap.sh (apt-get install -y chromium), or set FURNISH_CHROMIUM")
    return path


@dataclass
class PageLoad:
    """What loading a page gave.

    Attributes
    ----------
    state : str
        ``document.body.dataset.state`` at the end (``"ready"``, ``"error"``, or ``"loading"`` on a timeout).
    errors : list of str
        Console errors, uncaught exceptions and log entries of level error, in order.
    console : list of (str, str)
        Every console call and log entry: (level, text).
    requests : list of str
        The URLs of every request the page made (its own file:// URL first).
    screenshot : bytes
        A PNG of the viewport.
    values : dict
        What the ``evaluate`` expressions gave, by expression (none unless ``state`` is ``"ready"``).
    hovers : list
        Per point of ``hover``: what the ``read`` expression gave after the mouse moved there.
    dragged : tuple or None
        With ``drag``: (what ``drag_read`` gave after the drag, a PNG of the viewport then).
    """

    state: str
    errors: list = field(default_factory=list)
    console: list = field(default_factory=list)
    requests: list = field(default_factory=list)
    screenshot: bytes = b""
    values: dict = field(default_factory=dict)
    hovers: list = field(default_factory=list)
    dragged: tuple | None = None


class _Page:
    """Commands to a page target and the events between their replies."""

    def __init__(self, url: str):
        import websocket

        self.ws = websocket.create_connection(url, timeout=30, suppress_origin=True)
        self.next_id = 0
        self.load = PageLoad(state="loading")

    def send(self, method: str, params: dict | None = None, timeout: float = 60.0) -> dict:
        self.next_id += 1
        mine = self.next_id
        self.ws.send(json.dumps({"id": mine, "method": method, "params": params or {}}))
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == mine:
                assert "error" not in msg, f"DevTools {method}: {msg['error']}"
                return msg.get("result", {})
            self.event(msg)
        raise AssertionError(f"DevTools {method}: no reply in {timeout:g} s")

    def event(self, msg: dict) -> None:
        method, p = msg.get("method"), msg.get("params", {})
        load = self.load
        if method == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            load.console.append((p.get("type", ""), text))
            if p.get("type") in ("error", "assert"):
                load.errors.append(f"console.{p.get('type')}: {text}")
        elif method == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            load.errors.append("uncaught: " + str(d.get("exception", {}).get("description") or d.get("text")))
        elif method == "Log.entryAdded":
            e = p.get("entry", {})
            load.console.append((e.get("level", ""), e.get("text", "")))
            if e.get("level") == "error":
                load.errors.append(f"log: {e.get('text')} ({e.get('url', '')})")
        elif method == "Network.requestWillBeSent":
            load.requests.append(p.get("request", {}).get("url", ""))

    def evaluate(self, expression: str):
        got = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        assert "exceptionDetails" not in got, f"{expression}: {got['exceptionDetails']}"
        return got.get("result", {}).get("value")


def load_page(path: Path, width: int = 1400, height: int = 860, timeout: float = 90.0, evaluate=(), hover=None,
              read: str | None = None, drag=None, drag_read: str | None = None) -> PageLoad:
    """Open ``path`` in headless Chromium at ``width`` x ``height`` CSS pixels and wait (at most
    ``timeout`` seconds) for its ``document.body.dataset.state`` to leave ``"loading"``; then
    evaluate each of ``evaluate`` (JSON values), take a screenshot, and move the mouse to each point
    the JS expression ``hover`` gives (a list of ``{x, y}`` or null), reading the expression ``read``
    after each move; last, with ``drag`` ``(x0, y0, x1, y1)``, drag the mouse with its left button
    held from one point to the other, then evaluate ``drag_read`` and take a second screenshot."""
    exe = chromium()
    with tempfile.TemporaryDirectory(prefix="furnish-chromium-") as base, tempfile.TemporaryFile() as log:
        profile, scratch = Path(base) / "profile", Path(base) / "tmp"  # its temporary files too: all removed after
        scratch.mkdir()
        proc = subprocess.Popen([exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}", "about:blank"],
                                stdout=subprocess.DEVNULL, stderr=log, env=dict(os.environ, TMPDIR=str(scratch)),
                                process_group=0)  # its helpers in its group
        try:
            port_file = profile / "DevToolsActivePort"
            end = time.monotonic() + 60
            while not (port_file.exists() and port_file.read_text().strip()):
                if proc.poll() is not None:
                    log.seek(0)
                    raise AssertionError(f"{exe} stopped at start: {log.read().decode(errors='replace')[-2000:]}")
                assert time.monotonic() < end, f"{exe} did not open its DevTools port in 60 s"
                time.sleep(0.1)
            port = int(port_file.read_text().split()[0])
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30) as reply:
                targets = json.loads(reply.read())
            target = next(t for t in targets if t.get("type") == "page")
            page = _Page(target["webSocketDebuggerUrl"])
            try:
                for domain in ("Runtime", "Log", "Network", "Page"):
                    page.send(f"{domain}.enable")
                page.send("Emulation.setDeviceMetricsOverride", {"width": width, "height": height, "deviceScaleFactor": 1,
                                                                  "mobile": False})
                page.send("Page.navigate", {"url": Path(path).resolve().as_uri()})
                end = time.monotonic() + timeout
                state = "loading"
                while time.monotonic() < end:
                    state = page.evaluate("document.body ? document.body.dataset.state || 'loading' : 'loading'")
                    if state not in ("loading", None):
                        break
                    time.sleep(0.25)
                page.load.state = state
                for expr in evaluate if state == "ready" else ():
                    page.load.values[expr] = page.evaluate(f"JSON.parse(JSON.stringify({expr}))")
                shot = page.send("Page.captureScreenshot", {"format": "png"})
                page.load.screenshot = base64.b64decode(shot["data"])
                if hover is not None and state == "ready":
                    for point in page.evaluate(hover) or []:
                        if point is None:
                            page.load.hovers.append(None)
                            continue
                        page.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": point["x"], "y": point["y"]})
                        page.load.hovers.append(page.evaluate(read) if read else None)
                if drag is not None and state == "ready":
                    x0, y0, x1, y1 = drag
                    mouse = lambda kind, x, y, **kw: page.send("Input.dispatchMouseEvent", {  # noqa: E731
                        "type": kind, "x": x, "y": y, "button": "left", **kw})
                    mouse("mouseMoved", x0, y0)
                    mouse("mousePressed", x0, y0, clickCount=1, buttons=1)
                    for k in range(1, 11):
                        mouse("mouseMoved", x0 + (x1 - x0) * k / 10, y0 + (y1 - y0) * k / 10, buttons=1)
                    mouse("mouseReleased", x1, y1, clickCount=1)
                    after = page.send("Page.captureScreenshot", {"format": "png"})
                    page.load.dragged = (page.evaluate(drag_read) if drag_read else None, base64.b64decode(after["data"]))
                return page.load
            finally:
                page.ws.close()
        finally:
            _stop(proc)


def _stop(proc) -> None:
    """End the Chromium started as ``proc`` and its helper processes (its process group), and wait until
    none is left (one still writing into its profile would stop the profile's removal)."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        pass
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    end = time.monotonic() + 20
    while True:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        if time.monotonic() > end:
            os.killpg(proc.pid, signal.SIGKILL)
            end = time.monotonic() + 20
        time.sleep(0.05)

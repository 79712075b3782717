"""Drive a headless Chromium through the DevTools protocol over a pipe (standard library only).

Used by the tests to check the viewer page in a real browser and to take the README
screenshot.  Chromium is started with ``--remote-debugging-pipe``: it reads protocol
messages from file descriptor 3 and writes its answers to descriptor 4, each message one
JSON text ended by a NUL byte.  No network port, no websocket package.

Command line (screenshot of a page)::

    python -m sodacan.viz._chromium view.html docs/viewer.png [--size 1200x800] [--at 3.0]
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

__all__ = ["Chromium", "find_chromium", "BrowserError"]

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--disable-extensions", "--mute-audio", "--hide-scrollbars",
         "--no-default-browser-check", "--remote-debugging-pipe")


class BrowserError(RuntimeError):
    """Chromium failed to start, answered with an error, or timed out."""


def find_chromium() -> str | None:
    """Path of a Chromium binary: ``$SODACAN_CHROMIUM``, ``/usr/bin/chromium`` or one on PATH."""
    env = os.environ.get("SODACAN_CHROMIUM")
    if env:
        return env if os.access(env, os.X_OK) else None
    for name in ("/usr/bin/chromium", "chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


class Chromium:
    """One headless browser with one page; use as a context manager.

    ``events`` collects every protocol event of the page (console, exceptions, log).
    """

    def __init__(self, executable: str | None = None, width: int = 1200, height: int = 800,
                 timeout: float = 30.0) -> None:
        exe = executable or find_chromium()
        if exe is None:
            raise BrowserError("chromium not found")
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix="sodacan-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def child_fds() -> None:  # in the child before exec: put the pipe ends on fds 3 and 4
            a = fcntl.fcntl(to_child_r, fcntl.F_DUPFD_CLOEXEC, 10)  # first out of the way of 3 and 4
            b = fcntl.fcntl(from_child_w, fcntl.F_DUPFD_CLOEXEC, 10)
            os.dup2(a, 3)  # dup2 leaves the copies inheritable
            os.dup2(b, 4)

        args = [exe, *FLAGS, f"--user-data-dir={self.profile}", f"--window-size={width},{height}", "about:blank"]
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, preexec_fn=child_fds, close_fds=False)
        os.close(to_child_r)
        os.close(from_child_w)
        self._id = 0
        self._replies: dict[int, Any] = {}
        self._cond = threading.Condition()
        self.events: list[dict[str, Any]] = []
        self._event_q: queue.Queue[dict[str, Any]] = queue.Queue()
        self._closed = False
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self._stderr: list[bytes] = []
        threading.Thread(target=self._drain_stderr, daemon=True).start()
        self.session: str | None = None
        try:
            target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            for method in ("Runtime.enable", "Log.enable", "Page.enable"):
                self.call(method, session=True)
            self.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": height,
                                                             "deviceScaleFactor": 1, "mobile": False}, session=True)
        except Exception:
            self.close()
            raise

    # ---- plumbing ---------------------------------------------------------------------------
    def _drain_stderr(self) -> None:
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            if len(self._stderr) < 200:
                self._stderr.append(line)

    def _read(self) -> None:
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_child, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._closed = True
                    self._cond.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                if "id" in msg:
                    with self._cond:
                        self._replies[msg["id"]] = msg
                        self._cond.notify_all()
                else:
                    self.events.append(msg)
                    self._event_q.put(msg)

    def call(self, method: str, params: dict[str, Any] | None = None, *, session: bool = False,
             timeout: float | None = None) -> Any:
        """Send one command and wait for its result (raises :class:`BrowserError` on error)."""
        self._id += 1
        mid = self._id
        msg: dict[str, Any] = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self.session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + (timeout or self.timeout)
        with self._cond:
            while mid not in self._replies:
                left = deadline - time.monotonic()
                if self._closed or left <= 0:
                    why = "browser exited" if self._closed else "timed out"
                    err = b"".join(self._stderr[-5:]).decode(errors="replace").strip()
                    raise BrowserError(f"{method}: {why}" + (f" ({err})" if err else ""))
                self._cond.wait(left)
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise BrowserError(f"{method}: {reply['error'].get('message', reply['error'])}")
        return reply.get("result", {})

    def wait_event(self, method: str, timeout: float | None = None) -> dict[str, Any]:
        """The next event called ``method`` (events already seen are not waited for again)."""
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError(f"no {method} event within the timeout")
            try:
                ev = self._event_q.get(timeout=left)
            except queue.Empty:
                continue
            if ev.get("method") == method:
                return ev

    # ---- page helpers -----------------------------------------------------------------------
    def goto(self, url_or_path: str | Path) -> None:
        """Open a URL or a local file and wait for its load event."""
        url = str(url_or_path)
        if "://" not in url and not url.startswith(("about:", "data:")):
            url = Path(url).resolve().as_uri()
        while not self._event_q.empty():
            self._event_q.get_nowait()
        res = self.call("Page.navigate", {"url": url}, session=True)
        if res.get("errorText"):
            raise BrowserError(f"cannot open {url}: {res['errorText']}")
        self.wait_event("Page.loadEventFired")

    def evaluate(self, expression: str, *, await_promise: bool = True) -> Any:
        """Value of a JavaScript expression in the page (JSON-serialisable results)."""
        res = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": await_promise}, session=True)
        if "exceptionDetails" in res:
            d = res["exceptionDetails"]
            text = d.get("exception", {}).get("description") or d.get("text")
            raise BrowserError(f"JavaScript error: {text}")
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, timeout: float = 10.0, poll: float = 0.05) -> Any:
        """Poll until the expression is truthy; returns its value."""
        deadline = time.monotonic() + timeout
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise BrowserError(f"timed out waiting for {expression!r}")
            time.sleep(poll)

    def screenshot(self) -> bytes:
        """PNG of the page's viewport."""
        return base64.b64decode(self.call("Page.captureScreenshot", {"format": "png"}, session=True)["data"])

    def errors(self) -> list[str]:
        """Console errors, uncaught exceptions and error log entries seen so far."""
        found = []
        for ev in self.events:
            m, p = ev.get("method"), ev.get("params", {})
            if m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                found.append("exception: " + (d.get("exception", {}).get("description") or d.get("text", "")))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                found.append("console.error: " + " ".join(str(a.get("value", a.get("description", "")))
                                                          for a in p.get("args", [])))
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                e = p["entry"]
                found.append(f"log: {e.get('text', '')} {e.get('url', '')}".strip())
        return found

    def close(self) -> None:
        """Close the browser and remove its profile."""
        if self.proc.poll() is None:
            try:
                self.call("Browser.close", timeout=5)
            except Exception:  # noqa: BLE001 - closing anyway
                pass
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self) -> "Chromium":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _main(argv: list[str] | None = None) -> None:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m sodacan.viz._chromium", description="Screenshot of a viewer page.")
    ap.add_argument("page")
    ap.add_argument("png")
    ap.add_argument("--size", default="1200x800")
    ap.add_argument("--at", type=float, default=None, help="pause at this simulation time first")
    args = ap.parse_args(argv)
    w, h = (int(x) for x in args.size.lower().split("x"))
    with Chromium(width=w, height=h) as br:
        br.goto(args.page)
        br.wait_for("document.documentElement.dataset.ready === '1'")
        if args.at is not None:
            br.evaluate(f"sodacanViewer.pause(); sodacanViewer.seek({args.at}); true")
        time.sleep(0.3)
        Path(args.png).write_bytes(br.screenshot())
        for e in br.errors():
            print("page error:", e)


if __name__ == "__main__":
    _main()

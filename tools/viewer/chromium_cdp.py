#!/usr/bin/python3
"""Drives headless Chromium through the DevTools protocol over a pipe.

Chromium's --remote-debugging-pipe speaks the protocol on file descriptors 3
(commands in) and 4 (answers and events out), each message JSON ended by a
NUL byte: no WebSocket library, no port, nothing from a package registry.
Used by the viewer's browser test (tests/viewer/browser_test.py) and the
README screenshot (tools/viewer/screenshot.py).

    with Chromium() as browser:
        page = browser.open_page("file:///tmp/episode.html", width=1280, height=800)
        page.evaluate("document.title")
        page.press("ArrowRight")
        png = page.screenshot()
        page.errors   # console errors and uncaught exceptions, as text

Every wait is bounded; a browser that does not answer raises TimeoutError.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from typing import Any, Dict, List, Optional

CHROMIUM = "/usr/bin/chromium"

# windowsVirtualKeyCode of the keys the viewer handles.
KEY_CODES = {"ArrowLeft": 37, "ArrowRight": 39, "Home": 36, "End": 35, " ": 32}


class Page:
    """One tab, attached through a flat session."""

    def __init__(self, browser: "Chromium", session_id: str):
        self.browser = browser
        self.session_id = session_id
        # Console errors, uncaught exceptions and browser log errors, in order.
        self.errors: List[str] = []

    def call(self, method: str, params: Optional[Dict[str, Any]] = None,
             timeout: float = 30.0) -> Dict[str, Any]:
        return self.browser.call(method, params, session_id=self.session_id, timeout=timeout)

    def evaluate(self, expression: str, timeout: float = 30.0) -> Any:
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True}, timeout=timeout)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise RuntimeError(f"evaluate({expression!r}) threw: {text}")
        return result["result"].get("value")

    def press(self, key: str) -> None:
        code = KEY_CODES[key]
        base = {"key": key, "code": "Space" if key == " " else key,
                "windowsVirtualKeyCode": code, "nativeVirtualKeyCode": code}
        self.call("Input.dispatchKeyEvent", dict(base, type="rawKeyDown"))
        self.call("Input.dispatchKeyEvent", dict(base, type="keyUp"))

    def screenshot(self) -> bytes:
        data = self.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": False})
        return base64.b64decode(data["data"])


class Chromium:
    """A headless Chromium with its own throw-away profile."""

    def __init__(self, binary: str = CHROMIUM, timeout: float = 60.0):
        if not os.access(binary, os.X_OK):
            raise FileNotFoundError(f"{binary} is not there (Debian's package chromium)")
        self.binary = binary
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix="rbplan-chromium-")
        self.process: Optional[subprocess.Popen] = None
        self._next_id = 0
        self._buffer = b""
        self._pages: Dict[str, Page] = {}

    def __enter__(self) -> "Chromium":
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def plumb() -> None:  # in the child: the protocol's fds 3 and 4
            # Moved out of the way first: a pipe end may itself be fd 3 or 4,
            # and dup2 onto itself would leave its close-on-exec flag set.
            high_r = os.dup(to_chrome_r)
            high_w = os.dup(from_chrome_w)
            os.dup2(high_r, 3, inheritable=True)
            os.dup2(high_w, 4, inheritable=True)

        args = [self.binary, "--headless=new", "--remote-debugging-pipe", "--disable-gpu",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-sync", "--mute-audio",
                "--hide-scrollbars", f"--user-data-dir={self.profile}", "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium refuses to run its sandbox as root
        self.process = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, preexec_fn=plumb,
                                        close_fds=False)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        return self

    def __exit__(self, *exc: Any) -> None:
        try:
            if self.process and self.process.poll() is None:
                try:
                    self.call("Browser.close", timeout=5)
                except Exception:  # noqa: BLE001 - closing is best effort, then kill
                    pass
                try:
                    self.process.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.process.kill()
                    self.process.wait(timeout=10)
        finally:
            for fd in (self._to_chrome, self._from_chrome):
                try:
                    os.close(fd)
                except OSError:
                    pass
            shutil.rmtree(self.profile, ignore_errors=True)

    # ---- protocol ----------------------------------------------------------

    def call(self, method: str, params: Optional[Dict[str, Any]] = None,
             session_id: Optional[str] = None, timeout: float = 30.0) -> Dict[str, Any]:
        self._next_id += 1
        message: Dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session_id:
            message["sessionId"] = session_id
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        want = self._next_id
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read(deadline, f"an answer to {method}")
            if reply.get("id") == want:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._event(reply)

    def wait_event(self, method: str, session_id: str, timeout: float = 30.0) -> Dict[str, Any]:
        deadline = time.monotonic() + timeout
        while True:
            message = self._read(deadline, method)
            self._event(message)
            if message.get("method") == method and message.get("sessionId") == session_id:
                return message.get("params", {})

    def _read(self, deadline: float, what: str) -> Dict[str, Any]:
        while b"\0" not in self._buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError(f"Chromium sent no {what} in time")
            ready, _, _ = select.select([self._from_chrome], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(self._from_chrome, 1 << 20)
            if not chunk:
                raise RuntimeError(f"Chromium closed the pipe (exit {self.process.poll()}) "
                                   f"while waiting for {what}")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def _event(self, message: Dict[str, Any]) -> None:
        page = self._pages.get(message.get("sessionId", ""))
        if page is None:
            return
        method, params = message.get("method"), message.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            texts = [str(a.get("value", a.get("description", ""))) for a in params.get("args", [])]
            page.errors.append("console." + params["type"] + ": " + " ".join(texts))
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            page.errors.append("exception: " + str(details.get("exception", {}).get(
                "description", details.get("text", ""))))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            page.errors.append(f"log: {entry.get('text')} {entry.get('url', '')}".strip())

    # ---- pages -------------------------------------------------------------

    def open_page(self, url: str, width: int = 1280, height: int = 800,
                  timeout: float = 30.0) -> Page:
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        page = Page(self, session)
        self._pages[session] = page
        for method in ("Runtime.enable", "Log.enable", "Page.enable"):
            page.call(method)
        page.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
        page.call("Page.navigate", {"url": url})
        self.wait_event("Page.loadEventFired", session, timeout=timeout)
        return page

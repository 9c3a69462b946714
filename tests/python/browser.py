"""Headless Chromium over the DevTools protocol (--remote-debugging-pipe).

check_page(html_path, screenshot_path) loads a local page, waits for its
load event and reports its images (src, naturalWidth, complete), console
errors, uncaught exceptions and failed requests; it saves a full-page PNG
screenshot.  No websocket library: Chromium reads NUL-terminated JSON
messages on fd 3 and writes them on fd 4.
"""

import base64
import fcntl
import json
import os
import pathlib
import select
import shutil
import subprocess
import tempfile
import time

CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
TIMEOUT_S = 30.0

IMAGES_JS = ("Array.from(document.images).map(i => ({src: i.getAttribute('src'),"
             " naturalWidth: i.naturalWidth, complete: i.complete}))")


class BrowserError(RuntimeError):
    pass


def _high_pipe():
    """os.pipe() with both ends on close-on-exec fds >= 10."""
    ends = []
    for fd in os.pipe():
        ends.append(fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10))
        os.close(fd)
    return tuple(ends)


class Chromium:
    """One Chromium process and its DevTools pipe."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="rotoropt-chromium-")
        # Chromium's fd 3 reads our commands, its fd 4 carries the replies.
        # Our ends stay close-on-exec; the child's ends are first moved to
        # fds >= 10 so that putting them on 3 and 4 cannot clobber either.
        to_child_r, self._to_child = _high_pipe()
        self._from_child, from_child_w = _high_pipe()
        args = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
                "--remote-debugging-pipe", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-sync",
                "--disable-component-update", "--mute-audio",
                "--hide-scrollbars", "--disable-dev-shm-usage",
                f"--user-data-dir={self.profile}",
                "--window-size=1200,900", "about:blank"]

        def wire_fds():  # in the child; dup2's copies are inheritable
            os.dup2(to_child_r, 3)
            os.dup2(from_child_w, 4)

        try:
            # close_fds=False: subprocess would close fds 3 and 4 after
            # wire_fds (pass_fds keeps only the parent's numbers); every
            # other fd of ours is close-on-exec anyway.
            self.proc = subprocess.Popen(
                args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, close_fds=False,
                preexec_fn=wire_fds)
        except BaseException:
            for fd in (to_child_r, from_child_w, self._to_child,
                       self._from_child):
                os.close(fd)
            shutil.rmtree(self.profile, ignore_errors=True)
            raise
        os.close(to_child_r)
        os.close(from_child_w)
        self._buffer = b""
        self._next_id = 0
        self.events = []  # (method, params, sessionId) in arrival order

    def close(self):
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)

    def _read_message(self, deadline):
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("timed out waiting for Chromium")
            ready, _, _ = select.select([self._from_child], [], [], left)
            if not ready:
                continue
            chunk = os.read(self._from_child, 1 << 16)
            if not chunk:
                raise BrowserError("Chromium closed the DevTools pipe "
                                   f"(exit code {self.proc.poll()})")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def send(self, method, params=None, session=None, timeout=TIMEOUT_S):
        """A command's result; events arriving meanwhile are kept."""
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            if "method" in reply:
                self.events.append((reply["method"], reply.get("params", {}),
                                    reply.get("sessionId")))

    def wait_for(self, method, session, timeout=TIMEOUT_S):
        """Wait until an event of that method has arrived for the session."""
        deadline = time.monotonic() + timeout
        seen = 0
        while True:
            for m, _, s in self.events[seen:]:
                if m == method and s == session:
                    return
            seen = len(self.events)
            try:
                reply = self._read_message(deadline)
            except BrowserError as err:
                raise BrowserError(f"waiting for {method}: {err}") from None
            if "method" in reply:
                self.events.append((reply["method"], reply.get("params", {}),
                                    reply.get("sessionId")))


def _console_text(params):
    parts = []
    for arg in params.get("args", []):
        parts.append(str(arg.get("value", arg.get("description", ""))))
    return " ".join(parts)


def check_page(html_path, screenshot_path):
    url = pathlib.Path(html_path).resolve().as_uri()
    browser = Chromium()
    try:
        target = browser.send("Target.createTarget", {"url": "about:blank"})
        session = browser.send("Target.attachToTarget", {
            "targetId": target["targetId"], "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            browser.send(f"{domain}.enable", session=session)
        browser.send("Page.navigate", {"url": url}, session=session)
        browser.wait_for("Page.loadEventFired", session)
        images = browser.send("Runtime.evaluate", {
            "expression": IMAGES_JS, "returnByValue": True},
            session=session)["result"]["value"]
        metrics = browser.send("Page.getLayoutMetrics", session=session)
        size = metrics.get("cssContentSize") or metrics["contentSize"]
        shot = browser.send("Page.captureScreenshot", {
            "format": "png", "captureBeyondViewport": True,
            "clip": {"x": 0, "y": 0, "width": size["width"],
                     "height": size["height"], "scale": 1}},
            session=session, timeout=60)
        pathlib.Path(screenshot_path).write_bytes(
            base64.b64decode(shot["data"]))
        report = {"images": images, "console_errors": [], "exceptions": [],
                  "failed_requests": []}
        urls = {}  # requestId -> URL, for the failed requests
        for method, params, s in browser.events:
            if s != session:
                continue
            if method == "Network.requestWillBeSent":
                urls[params["requestId"]] = params["request"]["url"]
            if method == "Runtime.consoleAPICalled" \
                    and params.get("type") == "error":
                report["console_errors"].append(_console_text(params))
            elif method == "Log.entryAdded" \
                    and params["entry"].get("level") == "error" \
                    and params["entry"].get("source") != "network":
                # (a failed load is reported once, under failed_requests)
                entry = params["entry"]
                report["console_errors"].append(
                    f"{entry.get('text', '')} {entry.get('url', '')}".strip())
            elif method == "Runtime.exceptionThrown":
                details = params["exceptionDetails"]
                report["exceptions"].append(
                    details.get("exception", {}).get("description")
                    or details.get("text", ""))
            elif method == "Network.loadingFailed":
                url = urls.get(params["requestId"], params["requestId"])
                report["failed_requests"].append(
                    f"{url}: {params.get('errorText')}")
        return report
    finally:
        browser.close()

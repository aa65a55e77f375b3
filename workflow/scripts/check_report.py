"""Open a Snakemake report in headless Chromium: it loads, and every image in it renders.

    python workflow/scripts/check_report.py report.html [--screenshot shot.png] [--show rheology]

Drives Chromium over the DevTools protocol (``--remote-debugging-pipe``: JSON messages ended
by NUL on file descriptors 3 and 4). It loads the report, waits for its app to draw the menu,
then shows every image result of the report the way a click on it does (``app.setView``) and
checks that the ``<img>`` the report draws is decoded (``complete`` and ``naturalWidth > 0``).
Every result must have a caption; every HTML result (tables) must be a whole page. Finally
it shows the figure whose path contains ``--show`` with its caption, and takes a screenshot.

Prints one line per result; exit 1 when any check fails, 2 when there is no Chromium.
"""

from __future__ import annotations

import argparse
import base64
import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHROMIUM = ("chromium", "chromium-browser", "google-chrome")
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-pipe")

#: Wait for the report's app, then list its results (path, mime type, caption text).
LIST_RESULTS = """(async () => {
  const t0 = Date.now();
  while (typeof results === "undefined" || typeof app === "undefined"
         || document.querySelector("nav") === null) {
    if (Date.now() - t0 > 30000) return {error: "the report's app did not render in 30 s"};
    await new Promise(r => setTimeout(r, 100));
  }
  return {results: Object.entries(results).map(([path, r]) => ({
    path: path, mime: r.mime_type,
    caption: r.caption.replace(/<[^>]*>/g, " ").replace(/\\s+/g, " ").trim(),
    html_page: r.mime_type === "text/html"
      && new TextDecoder().decode(Uint8Array.from(atob(r.data_uri.split(",")[1]),
                                                  c => c.charCodeAt(0))).includes("</html>"),
  }))};
})()"""

#: Show one image result as a click does; wait for the report's <img> to be decoded.
SHOW_IMAGE = """(async (path) => {
  const entry = results[path];
  app.setView({content: "img", contentPath: entry.data_uri, resultPath: path,
               navbarMode: "resultinfo"});
  const t0 = Date.now();
  while (Date.now() - t0 < 20000) {
    const img = [...document.querySelectorAll("img")].find(i => i.src === entry.data_uri);
    if (img && img.complete) {
      return {path: path, width: img.naturalWidth, height: img.naturalHeight};
    }
    await new Promise(r => setTimeout(r, 50));
  }
  return {path: path, width: 0, height: 0, error: "no decoded <img> after 20 s"};
})"""


class ChromiumError(RuntimeError):
    """Chromium did not start, or a DevTools command failed or timed out."""


def find_chromium() -> str | None:
    for name in CHROMIUM:
        if found := shutil.which(name):
            return found
    return None


class Browser:
    """One headless Chromium, one page, commands over the DevTools pipe."""

    def __init__(self, binary: str, width: int, height: int):
        self.profile = tempfile.mkdtemp(prefix="chuteflow-chromium-")
        to_chrome, self._send = os.pipe()
        self._recv, from_chrome = os.pipe()

        def pipes_on_3_and_4() -> None:  # in the child, before exec
            read_end = fcntl.fcntl(to_chrome, fcntl.F_DUPFD, 100)
            write_end = fcntl.fcntl(from_chrome, fcntl.F_DUPFD, 100)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self.log = open(Path(self.profile) / "chromium.log", "wb")  # noqa: SIM115
        self.proc = subprocess.Popen(
            [binary, *FLAGS, f"--user-data-dir={self.profile}",
             f"--window-size={width},{height}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log,
            preexec_fn=pipes_on_3_and_4, close_fds=False)
        os.close(to_chrome)
        os.close(from_chrome)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []
        try:
            target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            self.session = self.call("Target.attachToTarget",
                                     {"targetId": target, "flatten": True})["sessionId"]
            self.call("Page.enable", session=True)
            self.call("Runtime.enable", session=True)
            self.call("Emulation.setDeviceMetricsOverride", {
                "width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
                session=True)
        except (ChromiumError, OSError) as err:
            log = self.stderr()
            self.close()
            raise ChromiumError(
                f"Chromium did not answer on its DevTools pipe: {err}\n{log}") from None

    def _read_message(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            if time.monotonic() > deadline:
                raise ChromiumError("no answer from Chromium in time")
            chunk = os.read(self._recv, 1 << 20)
            if not chunk:
                raise ChromiumError(f"Chromium closed the DevTools pipe\n{self.stderr()}")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, *, session: bool = False,
             timeout: float = 60.0) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self.session
        os.write(self._send, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            answer = self._read_message(deadline)
            if answer.get("id") == self._next_id:
                if "error" in answer:
                    raise ChromiumError(f"{method}: {answer['error']}")
                return answer.get("result", {})
            self.events.append(answer)

    def wait_event(self, method: str, timeout: float = 60.0) -> dict:
        deadline = time.monotonic() + timeout
        while True:
            for event in self.events:
                if event.get("method") == method:
                    self.events.remove(event)
                    return event
            self.events.append(self._read_message(deadline))

    def evaluate(self, expression: str, timeout: float = 60.0):
        result = self.call("Runtime.evaluate", {
            "expression": expression, "awaitPromise": True, "returnByValue": True},
            session=True, timeout=timeout)
        if "exceptionDetails" in result:
            raise ChromiumError(f"page script failed: {result['exceptionDetails']}")
        return result["result"].get("value")

    def open(self, path: Path) -> None:
        self.call("Page.navigate", {"url": path.resolve().as_uri()}, session=True)
        self.wait_event("Page.loadEventFired")

    def screenshot(self, out: Path) -> None:
        data = self.call("Page.captureScreenshot", {"format": "png"}, session=True)["data"]
        tmp = out.with_name(out.name + ".tmp")
        tmp.write_bytes(base64.b64decode(data))
        tmp.replace(out)

    def stderr(self) -> str:
        self.log.flush()
        return (Path(self.profile) / "chromium.log").read_text(errors="replace")[-2000:]

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.call("Browser.close", timeout=10)
            except (ChromiumError, OSError):
                pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._send, self._recv):
            os.close(fd)
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


def check_report(report: Path, binary: str, screenshot: Path | None = None,
                 show: str = "rheology", size: tuple[int, int] = (1400, 900)) -> dict:
    """Every result of ``report``: images decoded as shown, captions, whole HTML pages."""
    browser = Browser(binary, *size)
    try:
        browser.open(report)
        listing = browser.evaluate(LIST_RESULTS)
        if "error" in listing:
            raise ChromiumError(listing["error"])
        images = []
        for result in listing["results"]:
            if result["mime"].startswith("image/"):
                shown = browser.evaluate(f"({SHOW_IMAGE})({json.dumps(result['path'])})")
                images.append(shown)
        problems = [f"{i['path']}: image not rendered ({i.get('error', 'naturalWidth 0')})"
                    for i in images if i["width"] <= 0]
        problems += [f"{r['path']}: no caption" for r in listing["results"] if not r["caption"]]
        problems += [f"{r['path']}: not a whole HTML page" for r in listing["results"]
                     if r["mime"] == "text/html" and not r["html_page"]]
        if screenshot is not None:
            pick = next((i["path"] for i in images if show in i["path"]),
                        images[0]["path"] if images else None)
            if pick is not None:
                browser.evaluate(f"({SHOW_IMAGE})({json.dumps(pick)})")
                browser.evaluate("new Promise(r => setTimeout(r, 500))")
            browser.screenshot(screenshot)
        return {"results": listing["results"], "images": images, "problems": problems}
    finally:
        browser.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", type=Path)
    parser.add_argument("--screenshot", type=Path, help="PNG of the report showing one figure")
    parser.add_argument("--show", default="rheology", help="part of the figure's path to show")
    args = parser.parse_args(argv)
    if not args.report.is_file():
        parser.error(f"{args.report}: no such report")
    binary = find_chromium()
    if binary is None:
        print(f"no Chromium ({', '.join(CHROMIUM)}): apt-get install chromium", file=sys.stderr)
        return 2
    outcome = check_report(args.report, binary, args.screenshot, args.show)
    sizes = {i["path"]: f"{i['width']}x{i['height']} px" for i in outcome["images"]}
    for result in outcome["results"]:
        shown = sizes.get(result["path"], result["mime"])
        print(f"{result['path']}: {shown}; caption {len(result['caption'])} characters")
    for problem in outcome["problems"]:
        print(f"FAILED {problem}", file=sys.stderr)
    print(f"{len(outcome['results'])} results, {len(outcome['images'])} images rendered, "
          f"{len(outcome['problems'])} problems")
    return 1 if outcome["problems"] else 0


if __name__ == "__main__":
    sys.exit(main())

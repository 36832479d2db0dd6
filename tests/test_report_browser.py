"""The run report in a real headless Chromium (Debian's ``chromium``; ``.ci/run`` installs it).

How the browser is observed
---------------------------
Chromium is started with ``--remote-debugging-pipe`` and driven over the DevTools
protocol (CDP) on that pipe: the test writes JSON commands on the browser's fd 3 and
reads replies and events from its fd 4 (:class:`Browser`). The domains ``Page``,
``Runtime``, ``Log`` and ``Network`` are enabled on a fresh page *before* the report is
opened, so the browser itself reports

* every request the page makes (``Network.requestWillBeSent``: the report's own
  ``file://`` URL and its inline ``data:`` figures are the only ones allowed),
* every console message and uncaught exception (``Runtime.consoleAPICalled``,
  ``Runtime.exceptionThrown``) and every browser log entry (``Log.entryAdded``: a
  refused resource, a Content-Security-Policy violation, a failed load).

Sizes, table rows and verdicts are read with ``Runtime.evaluate`` after layout (the
report itself holds no script); screenshots come from ``Page.captureScreenshot``, the
print layout from ``Page.printToPDF``. :func:`test_harness_sees_errors_and_requests`
proves that the observation can fail: pages with a console error, an outside request and
a policy violation are caught.

The tests skip (not fail) only when no Chromium executable is installed.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from test_report_study import grid_results

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt-get install -y chromium)")

DESKTOP = (1280, 800)
PHONE = (390, 844)
#: A4 in PostScript points; Chromium lays pages out in whole CSS pixels (1/96 in), so
#: its MediaBox is within 1 pt of the exact size
A4_PT = (595.28, 841.89)


class Browser:
    """Headless Chromium over CDP on a pipe (module docstring)."""

    def __init__(self, executable: str, profile: Path) -> None:
        r_in, w_in = os.pipe()  # we write commands into w_in; the browser reads r_in as fd 3
        r_out, w_out = os.pipe()  # the browser writes w_out as fd 4; we read r_out
        args = [
            executable, "--headless", "--disable-gpu", "--no-sandbox", "--remote-debugging-pipe",
            f"--user-data-dir={profile}", "--no-first-run", "--no-default-browser-check", "--disable-extensions",
            "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars",
            "--mute-audio", "about:blank",
        ]
        self.log = open(profile.parent / "chromium-stderr.log", "wb")
        self.proc = subprocess.Popen(
            # bash, not sh: dash redirects only the descriptors 0 to 9
            ["bash", "-c", 'exec "$@" 3<&"$CDP_IN" 4>&"$CDP_OUT"', "bash", *args],
            env={**os.environ, "CDP_IN": str(r_in), "CDP_OUT": str(w_out)},
            pass_fds=(r_in, w_out), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self.log,
        )
        os.close(r_in)
        os.close(w_out)
        self._w, self._r = w_in, r_out
        self._buf = b""
        self._id = 0
        self.events: list[dict[str, Any]] = []

    def send(self, method: str, params: dict[str, Any] | None = None, session: str | None = None,
             timeout: float = 60.0) -> dict[str, Any]:
        """Send one command and return its result; events that arrive meanwhile are kept."""
        self._id += 1
        msg: dict[str, Any] = {"id": self._id, "method": method, "params": params or {}}
        if session is not None:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" in self._buf:
                raw, self._buf = self._buf.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return reply["result"]
                self.events.append(reply)
            ready, _, _ = select.select([self._r], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                raise TimeoutError(f"{method}: no reply from Chromium in {timeout:g} s")
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                raise EOFError("Chromium closed the pipe")
            self._buf += chunk

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=10)
        except (RuntimeError, TimeoutError, EOFError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._w)
        os.close(self._r)
        self.log.close()


class Page:
    """One tab with Page, Runtime, Log and Network enabled before it opens ``url``."""

    def __init__(self, browser: Browser, url: str, size: tuple[int, int] = DESKTOP, mobile: bool = False) -> None:
        self.browser = browser
        self.url = url
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.target = target
        self.session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.send(f"{domain}.enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": size[0], "height": size[1], "deviceScaleFactor": 1, "mobile": mobile})
        self.first_event = len(browser.events)
        self.send("Page.navigate", {"url": url})
        deadline = time.monotonic() + 60
        while not any(e.get("method") == "Page.loadEventFired" for e in self._events()):
            if time.monotonic() > deadline:
                raise TimeoutError(f"{url} did not finish loading in 60 s")
            time.sleep(0.05)
            self.evaluate("1")  # a round trip: reads the events that arrived meanwhile
        time.sleep(0.5)  # late requests or messages (none are expected) would arrive here
        self.evaluate("1")

    def send(self, method: str, params: dict[str, Any] | None = None) -> dict[str, Any]:
        return self.browser.send(method, params, self.session)

    def _events(self) -> list[dict[str, Any]]:
        return [e for e in self.browser.events[self.first_event:] if e.get("sessionId") == self.session]

    def evaluate(self, expression: str) -> Any:
        reply = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True})
        if "exceptionDetails" in reply:
            raise RuntimeError(f"{expression}: {reply['exceptionDetails']}")
        return reply["result"].get("value")

    def requests(self) -> list[str]:
        return [e["params"]["request"]["url"] for e in self._events() if e.get("method") == "Network.requestWillBeSent"]

    def problems(self) -> list[str]:
        """Console errors and warnings, uncaught exceptions and error/warning log entries."""
        out = []
        for e in self._events():
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert", "warning"):
                out.append(f"console.{p['type']}: {[a.get('value', a.get('description')) for a in p.get('args', [])]}")
            elif m == "Runtime.exceptionThrown":
                out.append(f"exception: {p.get('exceptionDetails', {}).get('text')}")
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") in ("error", "warning"):
                out.append(f"log {p['entry']['level']}: {p['entry'].get('text')}")
        return out

    def screenshot(self, full_page: bool = False) -> bytes:
        params: dict[str, Any] = {"format": "png"}
        if full_page:
            w, h = self.evaluate("[document.documentElement.scrollWidth, document.documentElement.scrollHeight]")
            params.update({"captureBeyondViewport": True, "clip": {"x": 0, "y": 0, "width": w, "height": h, "scale": 1}})
        return base64.b64decode(self.send("Page.captureScreenshot", params)["data"])

    def close(self) -> None:
        self.browser.send("Target.closeTarget", {"targetId": self.target})


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The issue's command, as a user types it (in a subprocess): a failing run with a roof."""
    root = tmp_path_factory.mktemp("browser")
    cmd = [sys.executable, "-m", "sbhm", "simulate", "--model", "sbhm", "--peak-velocity", "10", "--headroom", "0.05",
           "--assess", "--out", str(root / "run1"), "--report"]
    done = subprocess.run(cmd, env=dict(os.environ), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert str(root / "run1" / "report.html") in done.stdout.splitlines()[-1]
    return root / "run1"


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Browser]:
    assert CHROMIUM is not None
    b = Browser(CHROMIUM, tmp_path_factory.mktemp("chromium") / "profile")
    yield b
    b.close()


@pytest.fixture(scope="module")
def desktop(browser: Browser, run_dir: Path) -> Iterator[Page]:
    page = Page(browser, (run_dir / "report.html").as_uri())
    yield page
    page.close()


# --------------------------------------------------------------------------- tests


def test_loads_with_no_console_error_and_no_request(desktop: Page) -> None:
    assert desktop.problems() == []
    requests = desktop.requests()
    assert requests[0] == desktop.url  # the page itself
    outside = [u for u in requests[1:] if not u.startswith("data:")]
    assert outside == []
    assert len(requests) >= 3  # and its inline figures, which the browser reports too


def test_harness_sees_errors_and_requests(browser: Browser, run_dir: Path, tmp_path: Path) -> None:
    """The negative controls: what the report must not do is seen when a page does it."""
    bad = tmp_path / "bad.html"
    bad.write_text('<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>bad</title></head><body>'
                   '<img src="http://127.0.0.1:9/x.png" alt="x"><script>console.error("boom")</script></body></html>')
    page = Page(browser, bad.as_uri())
    try:
        assert "http://127.0.0.1:9/x.png" in page.requests()
        assert any("boom" in p for p in page.problems())
    finally:
        page.close()
    # the report's own security policy refuses an outside image, and the browser says so
    html = (run_dir / "report.html").read_text()
    tampered = tmp_path / "tampered.html"
    tampered.write_text(html.replace("</main>", '<img src="http://127.0.0.1:9/y.png" alt="y"></main>'))
    page = Page(browser, tampered.as_uri())
    try:
        assert any("Content Security Policy" in p or "127.0.0.1:9/y.png" in p for p in page.problems()), page.problems()
    finally:
        page.close()


def _image(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg

    return np.asarray(mpimg.imread(io.BytesIO(png), format="png"))[..., :3]


def test_screenshot_is_not_blank(desktop: Page, tmp_path: Path) -> None:
    png = desktop.screenshot()
    img = _image(png)
    assert img.shape[:2] == (DESKTOP[1], DESKTOP[0])
    grey = img.mean(axis=2)
    inked = float(np.mean(grey < 0.8))  # text, rules, the banner's border
    assert 0.01 < inked < 0.6
    assert grey.std() > 0.05
    # the FAIL banner's red is on the first screen
    red = (img[..., 0] > 0.5) & (img[..., 1] < 0.25) & (img[..., 2] < 0.25)
    assert red.sum() > 200
    (tmp_path / "first-screen.png").write_bytes(png)


def test_criteria_table_has_one_row_per_criterion_with_its_verdict(desktop: Page, run_dir: Path) -> None:
    recorded = json.loads((run_dir / "criteria.json").read_text())["criteria"]
    rows = desktop.evaluate(
        "[...document.querySelectorAll('#criteria tbody tr')].map(r => "
        "[r.dataset.criterion, r.querySelector('td.verdict').innerText.trim(), r.cells.length])"
    )
    assert [r[0] for r in rows] == list(recorded)
    assert [r[1] for r in rows] == ["PASS" if c["passed"] else "FAIL" for c in recorded.values()]
    assert {r[2] for r in rows} == {7}  # criterion, value, limit, unit, margin, verdict, source
    assert {"PASS", "FAIL"} == {r[1] for r in rows}  # this run has both


def test_every_figure_has_a_size(desktop: Page) -> None:
    measure = ("[...document.querySelectorAll('figure img')].map(i => {const r = i.getBoundingClientRect(); "
               "return [i.closest('figure').id, i.complete, i.naturalWidth, i.naturalHeight, r.width, r.height, i.checkVisibility()]})")
    figures = desktop.evaluate(measure)
    assert {f[0] for f in figures} == {"fig-event", "fig-full", "fig-assessment"}
    for fid, complete, nw, nh, w, h, visible in figures:
        assert complete and nw > 0 and nh > 0, fid  # the inline data decoded
        if fid != "fig-full":
            assert visible and w > 0 and h > 0, fid
        else:
            assert not visible  # behind its click
    desktop.evaluate("document.querySelectorAll('details').forEach(d => d.open = true)")
    for fid, complete, nw, nh, w, h, visible in desktop.evaluate(measure):
        assert visible and w > 300 and h > 200 and abs(w / h - nw / nh) < 0.01, fid
    desktop.evaluate("document.querySelectorAll('details').forEach(d => d.open = false)")


def _first_screen_verdict(page: Page) -> tuple[str, float, float, float]:
    return tuple(page.evaluate(
        "(() => {const b = document.getElementById('verdict'); const r = b.getBoundingClientRect(); "
        "return [b.innerText, r.top, r.bottom, window.innerHeight]})()"
    ))  # type: ignore[return-value]


def test_a_failed_run_says_fail_on_the_first_screen(desktop: Page, browser: Browser, run_dir: Path) -> None:
    text, top, bottom, height = _first_screen_verdict(desktop)
    assert text.startswith("FAIL") and 0 <= top and bottom <= height
    assert "FAIL" in desktop.evaluate("document.title")
    phone = Page(browser, (run_dir / "report.html").as_uri(), PHONE, mobile=True)
    try:
        text, top, bottom, height = _first_screen_verdict(phone)
        assert text.startswith("FAIL") and 0 <= top and bottom <= height
        assert phone.problems() == []
    finally:
        phone.close()


def test_reads_on_a_phone(browser: Browser, run_dir: Path) -> None:
    """No sideways scrolling of the page on a 390 px wide phone; wide tables scroll in their own box."""
    page = Page(browser, (run_dir / "report.html").as_uri(), PHONE, mobile=True)
    try:
        width, inner = page.evaluate("[document.documentElement.scrollWidth, window.innerWidth]")
        assert inner == PHONE[0] and width <= inner
        widest = page.evaluate("Math.max(...[...document.querySelectorAll('figure img')].map(i => i.getBoundingClientRect().right))")
        assert widest <= inner
        font = page.evaluate("parseFloat(getComputedStyle(document.body).fontSize)")
        assert font >= 14
    finally:
        page.close()


def test_prints_on_a4(desktop: Page) -> None:
    pdf = base64.b64decode(desktop.send("Page.printToPDF", {"preferCSSPageSize": True, "printBackground": True})["data"])
    assert pdf.startswith(b"%PDF")
    boxes = {tuple(float(x) for x in m.split()) for m in re.findall(rb"/MediaBox\s*\[\s*([-\d.\s]+)\]", pdf)}
    assert boxes, "no page in the PDF"
    for x0, y0, x1, y1 in boxes:
        assert (x0, y0) == (0.0, 0.0) and abs(x1 - A4_PT[0]) < 1.0 and abs(y1 - A4_PT[1]) < 1.0
    # the figure behind a click prints too
    desktop.send("Emulation.setEmulatedMedia", {"media": "print"})
    try:
        visible = desktop.evaluate("document.querySelector('#fig-full img').checkVisibility()")
        banner = desktop.evaluate("getComputedStyle(document.getElementById('verdict')).printColorAdjust")
    finally:
        desktop.send("Emulation.setEmulatedMedia", {"media": ""})
    assert visible is True
    assert banner == "exact"


# --------------------------------------------------------------------------- study report


@pytest.fixture(scope="module")
def study_page(browser: Browser, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Page]:
    """The report of the synthetic 27-run grid of test_report_study.py (one run diverged)."""
    folder = tmp_path_factory.mktemp("study")
    grid_results().to_parquet(folder / "results.parquet")
    (folder / "study.toml").write_text('[study]\nname = "grid"\n')
    done = subprocess.run([sys.executable, "-m", "sbhm", "report", str(folder)], env=dict(os.environ),
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    page = Page(browser, (folder / "report.html").as_uri())
    yield page
    page.close()


def test_study_report_in_the_browser(study_page: Page) -> None:
    assert study_page.problems() == []
    assert [u for u in study_page.requests()[1:] if not u.startswith("data:")] == []
    text, top, bottom, height = _first_screen_verdict(study_page)
    assert text.startswith("FAIL") and bottom <= height
    rows = study_page.evaluate("[...document.querySelectorAll('#pass-rates tbody tr')].map(r => r.dataset.criterion)")
    assert rows == ["lumbar_compression", "dri", "all"]
    sizes = study_page.evaluate("[...document.querySelectorAll('figure img')].map(i => "
                                "[i.closest('figure').id, i.naturalWidth, i.getBoundingClientRect().height, i.checkVisibility()])")
    assert {s[0] for s in sizes} == {"fig-tornado", "fig-heatmap"}
    assert all(nw > 0 and h > 0 and visible for _, nw, h, visible in sizes)
    img = _image(study_page.screenshot())
    assert img.mean(axis=2).std() > 0.05

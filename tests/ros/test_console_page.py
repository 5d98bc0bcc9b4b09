"""The rig console (console/index.html) in a real browser: headless Chromium
opens the page from disk against a running node, the test drives the page's
own controls (speed, a damper switch), checks the rig's state over DDS, and
reads the pixels of a DevTools screenshot taken after data arrived (orbits
drawn, characteristic lines marked). ROTOR_RIG_SCREENSHOT=PATH keeps the
screenshot (docs/console.png is one)."""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from base64 import b64decode
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from websockets.sync.client import connect

from rig_helpers import latest_state, states

REPO = Path(__file__).resolve().parents[2]
PAGE = REPO / "console" / "index.html"
PORT = 8792
DEVTOOLS = 9333
# console.js's colours: the orbit trace, the LP and HP 1x lines, the fault's lines.
TRACE, LP, HP, FAULT = (76, 194, 255), (255, 176, 0), (255, 95, 210), (255, 64, 64)


class DevTools:
    """One page over the DevTools protocol."""

    def __init__(self, ws_url: str):
        self.ws = connect(ws_url, max_size=None, open_timeout=10, legacy=True)
        self.next = 0

    def call(self, method: str, **params):
        self.next += 1
        self.ws.send(json.dumps({"id": self.next, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv(timeout=30))
            if msg.get("id") == self.next:
                assert "error" not in msg, msg
                return msg["result"]

    def js(self, expression: str):
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        assert "exceptionDetails" not in r, r
        return r["result"].get("value")

    def wait(self, expression: str, timeout: float = 60.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.js(expression):
                return
            time.sleep(0.2)
        raise AssertionError(f"page: {expression} still false; status {self.js('JSON.stringify(consoleStatus)')}")


@pytest.fixture
def browser():
    exe = shutil.which("chromium")
    if exe is None:
        pytest.fail("chromium is missing: apt-get install chromium (launch-scripts/setup-ros-venv.sh does as root)")
    profile = tempfile.mkdtemp(prefix="rig-console-")
    proc = subprocess.Popen(
        # Never throttle the page's timers or rendering: nobody looks at it.
        [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
         "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
         "--disable-backgrounding-occluded-windows",
         f"--remote-debugging-port={DEVTOOLS}", f"--user-data-dir={profile}", "--window-size=1400,1180",
         "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{DEVTOOLS}/json/list", timeout=2) as r:
                    pages = [t for t in json.load(r) if t["type"] == "page"]
                if pages:
                    break
            except OSError:
                pass
            assert time.monotonic() < deadline, "chromium's DevTools endpoint did not come up"
            time.sleep(0.2)
        yield DevTools(pages[0]["webSocketDebuggerUrl"])
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)


def _count(img: np.ndarray, rect: dict, color, tol: int = 40) -> int:
    x0, y0 = int(rect["x"]), int(rect["y"])
    region = img[y0:y0 + int(rect["height"]), x0:x0 + int(rect["width"]), :3].astype(int)
    return int((np.abs(region - np.array(color)).max(axis=2) <= tol).sum())


def test_the_console_drives_the_rig_and_draws_it(ros, browser):
    ros.start_rig("-p", f"foxglove.port:={PORT}")
    st = states(ros)
    browser.call("Page.enable")
    browser.call("Emulation.setFocusEmulationEnabled", enabled=True)
    browser.call("Page.navigate", url=f"{PAGE.as_uri()}?ws=ws://127.0.0.1:{PORT}")
    browser.wait("typeof consoleStatus === 'object' && consoleStatus.blocks > 40 && consoleStatus.states > 5")

    # The page's controls, as a user would use them.
    browser.js("document.getElementById('speed-target').value = '560';"
               "document.getElementById('speed-ramp').value = '400';"
               "document.getElementById('speed-set').click()")
    latest_state(ros, st, lambda s: s.target_lp_speed_rad_s == 560.0 and abs(s.lp_speed_rad_s - 560.0) < 1.0)
    browser.wait("document.getElementById('damper-lp_front') !== null")
    browser.js("document.getElementById('damper-lp_front').click()")
    latest_state(ros, st, lambda s: list(s.sfd_enabled) == [True, False, False])
    assert browser.js("consoleStatus.errors.length") == 0, browser.js("consoleStatus.errors")

    # A full spectrum's worth of samples at the new speed, then the picture.
    ros.spin_for(1.5)
    browser.wait("consoleStatus.orbitPoints > 0 && consoleStatus.markers.length >= 3 && consoleStatus.frames > 20")
    # The page shows the rig as it is now (its state, not a stale frame).
    browser.wait("document.getElementById('lp-speed').textContent.startsWith('560')")
    markers = browser.js("consoleStatus.markers")
    shot = b64decode(browser.call("Page.captureScreenshot", format="png")["data"])
    keep = os.environ.get("ROTOR_RIG_SCREENSHOT")
    if keep:
        Path(keep).write_bytes(shot)
    img = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"))
    rects = json.loads(browser.js(
        "JSON.stringify(Object.fromEntries(['orbit-lp', 'orbit-hp', 'spectrum', 'envelope', 'waterfall']"
        ".map(id => [id, document.getElementById(id).getBoundingClientRect()])))"))
    counts = {
        "lp orbit": _count(img, rects["orbit-lp"], TRACE),
        "hp orbit": _count(img, rects["orbit-hp"], TRACE),
        "LP line": _count(img, rects["spectrum"], LP),
        "HP line": _count(img, rects["spectrum"], HP),
        "fault line": _count(img, rects["envelope"], FAULT),
    }
    print(f"console screenshot: {counts}; markers {markers}")
    # An orbit is a closed curve of hundreds of pixels; a marked line is a
    # dashed vertical line over most of its canvas's height (~100 pixels).
    assert counts["lp orbit"] > 300 and counts["hp orbit"] > 300, counts
    assert counts["LP line"] > 80 and counts["HP line"] > 80 and counts["fault line"] > 80, counts
    # The lines are where the rig's state puts them (560 rad/s = 89.13 Hz).
    assert any(m.startswith("LP 1×") and abs(float(m.split()[-2]) - 560 / (2 * np.pi)) < 0.5 for m in markers), markers

#!/usr/bin/env python3
"""Opens a `sweep report` page in a real headless browser (Debian's Chromium, driven by its
ChromeDriver over the W3C WebDriver protocol, with the standard library only) and checks it:
no error in the browser's console (script errors, failed loads), every figure's SVG drawn with
a non-zero size and with shapes in it, the sections present, no external resource requested.
Saves a screenshot beside the page (REPORT.png).

Usage: check_report.py REPORT.html [--figures fig-map,fig-rate,fig-wall] [--sections ...]
Exit status 0 when every check holds; 1 (naming each failure) otherwise.
"""
import argparse
import base64
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Driver:
    """A ChromeDriver session, spoken to over HTTP."""

    def __init__(self, chromedriver, chromium):
        self.port = free_port()
        self.proc = subprocess.Popen([chromedriver, f"--port={self.port}"], stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        self.base = f"http://127.0.0.1:{self.port}"
        for _ in range(100):
            try:
                self.call("GET", "/status")
                break
            except OSError:
                time.sleep(0.1)
        self.profile = tempfile.mkdtemp(prefix="chromium-")
        args = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--window-size=1100,900", f"--user-data-dir={self.profile}"]
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": chromium, "args": args},
            "goog:loggingPrefs": {"browser": "ALL", "performance": "ALL"},
        }}}
        self.sid = self.call("POST", "/session", caps)["sessionId"]

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=60) as r:
            return json.loads(r.read())["value"]

    def s(self, method, path, body=None):
        return self.call(method, f"/session/{self.sid}{path}", body)

    def run(self, script, *args):
        return self.s("POST", "/execute/sync", {"script": script, "args": list(args)})

    def logs(self, kind):
        return self.s("POST", "/se/log", {"type": kind})

    def quit(self):
        try:
            self.s("DELETE", "")
        finally:
            self.proc.terminate()
            self.proc.wait()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report")
    ap.add_argument("--figures", default="fig-map,fig-rate,fig-wall")
    ap.add_argument("--sections", default="status,plans,map,failures,timing")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--chromedriver", default="/usr/bin/chromedriver")
    a = ap.parse_args()
    path = os.path.abspath(a.report)
    d = Driver(a.chromedriver, a.chromium)
    failures = []
    try:
        d.s("POST", "/url", {"url": "file://" + path})
        title = d.run("return document.title;")
        if not title.startswith("wiper-jump study report"):
            failures.append(f"title is {title!r}")
        for sec in filter(None, a.sections.split(",")):
            if not d.run("return !!document.getElementById(arguments[0]);", sec):
                failures.append(f"section #{sec} missing")
        for fig in filter(None, a.figures.split(",")):
            got = d.run("""
                const f = document.getElementById(arguments[0]);
                if (!f) return null;
                const s = f.querySelector('svg');
                if (!s) return {svg: false};
                const r = s.getBoundingClientRect();
                return {svg: true, w: r.width, h: r.height,
                        shapes: s.querySelectorAll('rect,circle,polyline').length,
                        caption: (f.querySelector('figcaption') || {}).textContent || ''};
            """, fig)
            if got is None:
                failures.append(f"figure #{fig} missing")
            elif not got["svg"] or got["w"] < 100 or got["h"] < 100 or got["shapes"] < 2 or not got["caption"]:
                failures.append(f"figure #{fig} not drawn: {got}")
            else:
                print(f"figure #{fig}: {got['w']:.0f}x{got['h']:.0f} px, {got['shapes']} shapes")
        # What the page asked the network for: nothing but itself.
        urls = set()
        for e in d.logs("performance"):
            m = json.loads(e["message"])["message"]
            if m.get("method") == "Network.requestWillBeSent":
                urls.add(m["params"]["request"]["url"])
        # (The browser's own new-tab page loads chrome:// resources before the navigation.)
        urls = {u for u in urls if not u.startswith(("chrome://", "chrome-untrusted://", "devtools://"))}
        external = sorted(u for u in urls if u != "file://" + path and not u.startswith("data:"))
        if external:
            failures.append(f"external requests: {external}")
        errors = [e for e in d.logs("browser") if e.get("level") in ("SEVERE", "WARNING")]
        if errors:
            failures.append(f"console errors: {errors}")
        png = base64.b64decode(d.s("GET", "/screenshot"))
        shot = os.path.splitext(path)[0] + ".png"
        with open(shot, "wb") as f:
            f.write(png)
        print(f"console: {len(errors)} errors or warnings; requests: {len(urls)} (the page only); screenshot {shot}")
    finally:
        d.quit()
    if failures:
        for f in failures:
            print("FAIL:", f)
        sys.exit(1)
    print(f"the report passed in Chromium: {path}")


if __name__ == "__main__":
    main()

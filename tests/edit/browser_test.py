#!/usr/bin/python3
"""End-to-end test of the browser editor (sam-annotate edit --serve) in a real headless browser.

Starts the editor on a map, opens the page in Debian's chromium through its remote-debugging
protocol (python3-websocket, no npm), and works it the way a person does: real key presses
and mouse clicks at the nodes' screen positions. It places a 4-arm junction with the junction
helper, adds two changepoints and joins them with a go-forward edge (its reverse comes too),
joins the second one to the junction's west arm, saves with Ctrl+S, stops the server with
SIGINT and checks the saved GraphML with `sam-annotate validate`. A screenshot of the page
goes to --screenshot (docs/editor.md shows it).

Exit 0 pass, 1 fail, 77 skip (no chromium or python3-websocket: ctest SKIP_RETURN_CODE).
"""
import argparse
import base64
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIP = 77


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


class Page:
    """A page target of the browser, driven over the DevTools protocol."""

    def __init__(self, ws_url, websocket):
        self.ws = websocket.create_connection(ws_url, timeout=30)
        self.next_id = 0

    def call(self, method, **params):
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my_id:
                if "error" in msg:
                    fail(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def eval(self, expr, await_promise=True):
        r = self.call("Runtime.evaluate", expression=expr, awaitPromise=await_promise, returnByValue=True)
        if "exceptionDetails" in r:
            fail(f"page script failed: {expr}: {r['exceptionDetails'].get('text')} "
                 f"{r['exceptionDetails'].get('exception', {}).get('description', '')}")
        return r.get("result", {}).get("value")

    def key(self, key, code, text=None, modifiers=0):
        params = dict(key=key, code=code, modifiers=modifiers)
        if text:
            self.call("Input.dispatchKeyEvent", type="keyDown", text=text, **params)
        else:
            self.call("Input.dispatchKeyEvent", type="rawKeyDown", **params)
        self.call("Input.dispatchKeyEvent", type="keyUp", **params)
        self.idle()

    def click_at(self, x, y, modifiers=0):
        for t in ("mouseMoved", "mousePressed", "mouseReleased"):
            extra = {} if t == "mouseMoved" else dict(button="left", clickCount=1)
            self.call("Input.dispatchMouseEvent", type=t, x=x, y=y, modifiers=modifiers, **extra)
        self.idle()

    def click_pixel(self, px, py, modifiers=0):
        x, y = self.eval(f"window.samEditor.toScreen({px}, {py})")
        self.click_at(x, y, modifiers)

    def idle(self):
        # Every request the page queued has come back.
        self.eval("window.samEditor ? window.samEditor.idle().then(() => true) : true")

    def state(self):
        return self.eval("JSON.stringify(window.samEditor.state())")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tool", required=True, help="the sam-annotate binary")
    ap.add_argument("--map", required=True, help="a map image (the cross example)")
    ap.add_argument("--screenshot", help="write the page's screenshot here (PNG)")
    args = ap.parse_args()

    try:
        import websocket  # python3-websocket
    except ImportError:
        print("SKIP: python3-websocket is not installed (scripts/install-deps installs it)")
        return SKIP
    chromium = find_chromium()
    if not chromium:
        print("SKIP: chromium is not installed (scripts/install-deps installs it)")
        return SKIP

    work = tempfile.mkdtemp(prefix="sam-editor-test-")
    out = os.path.join(work, "drawn.graphml")
    server = subprocess.Popen([args.tool, "edit", args.map, "--serve", "--type", "sketch", "-o", out],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    browser = None
    try:
        url = server.stdout.readline().strip()
        if not url.startswith("http://127.0.0.1:") or "token=" not in url:
            fail(f"the editor printed {url!r}, not its address; stderr: {server.stderr.read()}")

        # The page and the API refuse requests without the token.
        base = url.split("/?")[0]
        try:
            urllib.request.urlopen(base + "/api/state", timeout=10)
            fail("GET /api/state without the token was answered")
        except urllib.error.HTTPError as e:
            if e.code != 403:
                fail(f"GET /api/state without the token: HTTP {e.code}, expected 403")

        profile = os.path.join(work, "profile")
        browser = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--no-default-browser-check",
             "--disable-extensions", "--disable-background-networking", "--disable-dev-shm-usage",
             "--remote-debugging-port=0", f"--user-data-dir={profile}", "--window-size=1400,900", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = os.path.join(profile, "DevToolsActivePort")
        deadline = time.time() + 60
        while not os.path.exists(port_file) or os.path.getsize(port_file) == 0:
            if browser.poll() is not None:
                fail(f"chromium exited with {browser.returncode} before it opened its debugging port")
            if time.time() > deadline:
                fail("chromium did not open its debugging port within 60 s")
            time.sleep(0.1)
        port = int(open(port_file).read().split()[0])
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10))
        ws_url = next(t["webSocketDebuggerUrl"] for t in targets if t.get("type") == "page")
        page = Page(ws_url, websocket)
        page.call("Page.enable")
        page.call("Runtime.enable")
        page.call("Emulation.setDeviceMetricsOverride", width=1400, height=900, deviceScaleFactor=1, mobile=False)
        page.call("Page.navigate", url=url)
        deadline = time.time() + 30
        while not page.eval("!!(window.samEditor && window.samEditor.state())", await_promise=False):
            if time.time() > deadline:
                fail("the editor page did not load its state within 30 s")
            time.sleep(0.1)
        page.eval("window.samEditor.ready.then(() => true)")

        # Junction helper: centre, then the four arms, Enter.
        page.key("j", "KeyJ", "j")
        for p in [(300, 200), (80, 200), (520, 200), (300, 70), (300, 330)]:
            page.click_pixel(*p)
        page.key("Enter", "Enter", "\r")
        s = json.loads(page.state())
        if len(s["nodes"]) != 4 or len(s["edges"]) != 12:
            fail(f"the junction helper made {len(s['nodes'])} nodes and {len(s['edges'])} edges, expected 4 and 12")
        west = min(s["nodes"], key=lambda n: n["x"])

        # Two changepoints (the second pairs with the first), then F: go-forward both ways.
        page.key("c", "KeyC", "c")
        page.key("Escape", "Escape")
        page.click_pixel(110, 200)
        page.click_pixel(190, 200)
        page.key("f", "KeyF", "f")
        s = json.loads(page.state())
        if len(s["nodes"]) != 6 or len(s["edges"]) != 14:
            fail(f"after two changepoints and F: {len(s['nodes'])} nodes, {len(s['edges'])} edges; expected 6 and 14")
        second = next(n for n in s["nodes"] if abs(n["x"] - 190) < 1.5 and abs(n["y"] - 200) < 1.5)
        # Select the second new changepoint, Shift+click the west arm, A: the suggested edge.
        page.key("v", "KeyV", "v")
        page.click_pixel(second["x"], second["y"])
        page.click_pixel(west["x"], west["y"], modifiers=8)  # Shift
        page.key("a", "KeyA", "a")
        s = json.loads(page.state())
        link = [e for e in s["edges"] if {e["src"], e["dst"]} == {second["id"], west["id"]}]
        names = [b["name"] for b in s["behaviours"]]
        if len(link) != 2 or any(names[e["behaviour"]] != "go-forward" for e in link):
            fail(f"the suggested edge {second['id']} -> {west['id']}: {link}")
        if s["errors"] != 0:
            fail(f"the validator reports errors: {s['issues']}")
        if not s["dirty"]:
            fail("the page says nothing is unsaved after edits")

        # Reloading the page keeps the work (the server holds it).
        page.call("Page.reload")
        deadline = time.time() + 30
        while not page.eval("!!(window.samEditor && window.samEditor.state())", await_promise=False):
            if time.time() > deadline:
                fail("the page did not come back after a reload")
            time.sleep(0.1)
        if len(json.loads(page.state())["edges"]) != 16:
            fail("a reload lost edits")

        # Select the new edge for the picture, let the overlay load, take the screenshot.
        page.click_pixel(150, 200.0)
        time.sleep(0.5)
        if args.screenshot:
            shot = page.call("Page.captureScreenshot", format="png")
            with open(args.screenshot, "wb") as f:
                f.write(base64.b64decode(shot["data"]))

        page.key("s", "KeyS", modifiers=2)  # Ctrl+S
        if json.loads(page.state())["dirty"]:
            status = page.eval("document.getElementById('status').textContent", False)
            fail(f"Ctrl+S did not save: the page says {status!r}")
        if not os.path.exists(out):
            fail(f"Ctrl+S did not write {out}")
    finally:
        if browser:
            browser.kill()
            browser.wait()
        server.send_signal(signal.SIGINT)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            fail("the editor did not stop on SIGINT")
    if server.returncode != 0:
        fail(f"the editor exited with {server.returncode}: {server.stderr.read()}")

    v = subprocess.run([args.tool, "validate", out], capture_output=True, text=True)
    if v.returncode != 0:
        fail(f"sam-annotate validate {out}: exit {v.returncode}\n{v.stdout}{v.stderr}")
    shutil.rmtree(work, ignore_errors=True)
    print("PASS: junction, two changepoints and their edges added in the browser, saved, valid")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The reference site in a real browser: Debian's Chromium driven by Playwright (pointed at
the system browser: Playwright's own download is not used). The site is built by the
graspbench binary from the committed results, with two recorded physics trials; every page
is opened from file:// with no console error, every link and image resolves, a table sorts,
no page scrolls sideways at 390 px, axe-core finds no serious or critical violation, and a
replay opens (Rerun's viewer over HTTP where scripts/site's cache holds it, else its SVG
strip). Skipped, with the reason, only when Chromium is not installed.

Screenshots of the index, a leaderboard and a replay are written to $GRASPBENCH_SCREENSHOTS
when it is set (docs/site/ holds the committed ones)."""

import functools
import http.server
import json
import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from _cli import find_binary

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
AXE = ROOT / "target" / "site-tools" / "node_modules" / "axe-core" / "axe.min.js"
VIEWER = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "graspbench" / "rerun-notebook-0.36.3" / "rerun_notebook" / "static"
RUNS = ["results/bench/sim-kinematic-v1", "results/bench/sim-physics-v1", "results/reference/sim", "results/reference/sim-physics",
        "results/reference/lab", "results/reference/perception"]

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install -y chromium): the site's browser test is skipped")


def _binary():
    found = find_binary()
    assert found, "no graspbench binary: run `cargo build` or set GRASPBENCH_BIN"
    return str(found)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("site")
    replays = tmp / "replays"
    fmt = "rrd" if subprocess.run([sys.executable, "-c", "import rerun"]).returncode == 0 else "json"
    env = dict(os.environ, GRASPBENCH_PYTHON=sys.executable)
    subprocess.run([_binary(), "bench", "--task", "sim-physics-v1", "--epochs", "1", "--interactions", "1", "--learner", "random",
                    "--out", str(tmp / "run"), "--replay-dir", str(replays), "--replay-first", "2", "--replay-format", fmt],
                   check=True, cwd=ROOT, env=env, capture_output=True)
    suite_run = _suite_run(tmp)
    viewer = ["--viewer", str(VIEWER)] if (VIEWER / "widget.js").exists() else []
    out = tmp / "site"
    subprocess.run([_binary(), "site", *RUNS, str(suite_run), "--replays", str(replays), *viewer, "--out", str(out)], check=True,
                   cwd=ROOT, capture_output=True)
    return out


def _suite_run(tmp):
    """A suite task of five of the paper's objects (task new), one epoch of two learners: its
    objects get thumbnails and pages on the site."""
    objs = tmp / "objs"
    objs.mkdir()
    for name in ["balsa_block", "eraser", "flashlight", "spool", "stapler"]:
        for ext in ["obj", "toml"]:
            shutil.copy(ROOT / "objects" / f"{name}.{ext}", objs / f"{name}.{ext}")
    task = tmp / "five-objects.json"
    subprocess.run([_binary(), "task", "new", "--id", "five-objects", "--objects", str(objs), "--seed", "3", "--out", str(task),
                    "--epochs", "1", "--interactions", "24"], check=True, cwd=ROOT, capture_output=True)
    run = tmp / "suite-run"
    subprocess.run([_binary(), "bench", "--task-file", str(task), "--learner", "ie_id3", "--learner", "random", "--out", str(run)],
                   check=True, cwd=ROOT, capture_output=True)
    return run


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, url, width=1200):
    page = browser.new_page(viewport={"width": width, "height": 800})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.wait_for_load_state("load")
    return page, errors


def _shot(page, name):
    where = os.environ.get("GRASPBENCH_SCREENSHOTS")
    if where:
        Path(where).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(where) / name))


def test_every_page_loads_without_errors_links_resolve_and_fits_390_px(site, browser):
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 15
    for path in pages:
        page, errors = _open(browser, path.as_uri(), width=390)
        assert errors == [], f"{path}: {errors}"
        urls = page.eval_on_selector_all("a[href], img[src], link[href], script[src]", "els => els.map(e => e.href || e.src)")
        for url in urls:
            if url == "data:,":  # the empty icon, so that browsers ask for no favicon.ico
                continue
            parsed = urlparse(url)
            assert parsed.scheme == "file", f"{path} links outside the site: {url}"
            assert Path(unquote(parsed.path)).exists(), f"{path}: {url} does not resolve"
        wide = page.evaluate("document.documentElement.scrollWidth - window.innerWidth")
        assert wide <= 0, f"{path} scrolls sideways by {wide} px at 390 px"
        page.close()


def test_a_leaderboard_sorts_by_a_column(site, browser):
    board = next(site.glob("tasks/sim-kinematic-v1-*.html"))
    page, errors = _open(browser, board.as_uri())
    ranks = lambda: page.eval_on_selector_all("table.sortable >> nth=0 >> tbody tr td:first-child", "t => t.map(c => c.textContent)")
    assert ranks()[:3] == ["1", "2", "3"]
    page.click("table.sortable >> nth=0 >> thead th:nth-child(3) button")
    assert page.get_attribute("table.sortable >> nth=0 >> thead th:nth-child(3)", "aria-sort") == "ascending"
    assert ranks()[0] != "1", "the worst learner first after sorting by mean hit rate, ascending"
    assert errors == []
    _shot(page, "leaderboard.png")
    index, _ = _open(browser, (site / "index.html").as_uri())
    _shot(index, "index.png")


def test_an_object_page_opens_from_the_index_with_its_view_and_table(site, browser):
    index, errors = _open(browser, (site / "index.html").as_uri())
    thumbs = index.locator("ul.thumbs img")
    assert thumbs.count() == 5, "the five objects' thumbnails"
    assert index.evaluate("[...document.querySelectorAll('ul.thumbs img')].every(i => i.complete && i.naturalWidth > 0)")
    learners = json.loads((site.parent / "suite-run" / "summary.json").read_text())["learners"]
    name = sorted(set(learners["random"]["objects"]) & set(learners["ie_id3"]["objects"]))[0]  # one both learners met
    index.click(f"ul.thumbs a:has-text('{name}')")
    index.wait_for_load_state("load")
    assert index.url.endswith(f"/{name}.html"), index.url
    assert index.title().startswith(f"{name} in five-objects")
    view = index.locator("main figure img")
    assert view.count() == 1 and view.evaluate("i => i.complete && i.naturalWidth > 0"), "the object's view is drawn"
    learners = index.eval_on_selector_all("table.sortable tbody tr td:first-child", "t => t.map(c => c.textContent)")
    assert sorted(learners) == ["ie_id3", "random"], learners
    assert "Difficulty:" in index.content()
    assert errors == []
    _shot(index, "object.png")


def test_axe_finds_no_serious_violation(site, browser):
    assert AXE.exists(), f"axe-core is missing at {AXE}: scripts/test installs it (npm install --prefix target/site-tools axe-core)"
    for path in sorted(site.rglob("*.html")):
        page, _ = _open(browser, path.as_uri())
        page.add_script_tag(path=str(AXE))
        bad = page.evaluate("axe.run().then(r => r.violations.filter(v => ['serious', 'critical'].includes(v.impact))"
                            ".map(v => v.id + ': ' + v.nodes.map(n => n.target.join(' ')).join(', ')))")
        assert bad == [], f"{path}: {bad}"
        page.close()


def test_a_replay_opens_and_shows_its_first_frame(site, browser):
    trials = sorted((site / "replays" / "0").glob("*.html"))
    trial = next(p for p in trials if p.name != "index.html")
    if (site / "assets" / "rerun" / "widget.js").exists() and list(trial.parent.glob("*.rrd")):
        class Quiet(http.server.SimpleHTTPRequestHandler):
            def log_message(self, *args):
                pass

        handler = functools.partial(Quiet, directory=str(site))
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        try:
            url = f"http://127.0.0.1:{server.server_port}/{trial.relative_to(site).as_posix()}"
            loaded = []
            page = browser.new_page(viewport={"width": 1000, "height": 800})
            errors = []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("response", lambda r: loaded.append(r.status) if r.url.endswith(".rrd") else None)
            page.goto(url)
            page.wait_for_selector("#viewer canvas", timeout=120_000)
            page.wait_for_function("() => document.querySelector('#viewer canvas').width > 0", timeout=120_000)
            for _ in range(120):
                if loaded:
                    break
                page.wait_for_timeout(1_000)
            assert loaded == [200], "the viewer fetched the trial's recording"
            page.wait_for_timeout(10_000)
            assert errors == [], errors
            # A software-rendered viewer on a loaded machine can take long to paint.
            if os.environ.get("GRASPBENCH_SCREENSHOTS"):
                page.screenshot(path=str(Path(os.environ["GRASPBENCH_SCREENSHOTS"]) / "replay.png"), timeout=180_000)
        finally:
            server.shutdown()
    else:
        page, errors = _open(browser, trial.as_uri())
        assert page.evaluate("[...document.images].every(i => i.complete && i.naturalWidth > 0)")
        assert errors == []
        _shot(page, "replay.png")

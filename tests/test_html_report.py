"""delcheck plot FILE report.html: what the page carries, and the page itself in headless Chromium.

The browser tests need Chromium, its chromedriver and selenium (Debian's
``chromium`` and ``chromium-driver``; ``.ci/run`` installs them where apt-get
works). Without them they skip, saying which is missing.
"""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import tempfile
from pathlib import Path

import meshgen
import numpy as np
import oracle
import pytest
from click.testing import CliRunner

from delcheck.cli import main

ROOT = Path(__file__).resolve().parent.parent


def _blobs(html: str) -> dict:
    found = {}
    for name, dtype, data in re.findall(
        r'<script type="application/octet-stream" id="blob-([a-z_]+)" '
        r'data-dtype="([^"]+)">([^<]*)</script>',
        html,
    ):
        found[name] = np.frombuffer(base64.b64decode(data), dtype=np.dtype(dtype))
    return found


def _meta(html: str) -> dict:
    text = re.search(r'<script type="application/json" id="meta">(.*?)</script>', html, re.S).group(1)
    return json.loads(text.replace("<\\/", "</"))


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A flipped random mesh, a few unused points, its report."""
    d = tmp_path_factory.mktemp("small")
    pts, tris = meshgen.random_delaunay(120, 7)
    tris = meshgen.perturbed(pts, tris, 10, 7)
    keep = tris[~(tris == 5).any(axis=1)]  # vertex 5 unused: a hole in the mesh, a finding
    path = meshgen.write(d, pts, keep, "ply")
    out = d / "report.html"
    result = CliRunner().invoke(main, ["plot", str(path), str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return pts, keep, out


def test_payload_matches_the_oracle(small):
    pts, tris, out = small
    html = out.read_text()
    blobs, meta = _blobs(html), _meta(html)
    assert np.array_equal(blobs["points"].reshape(-1, 2), pts)
    assert np.array_equal(blobs["triangles"].reshape(-1, 3), tris)
    bad = blobs["bad"].reshape(-1, 4)
    ref = oracle.non_delaunay_edges(pts, tris)
    assert ref and sorted(((int(i), int(j)), (int(k), int(l))) for i, j, k, l in bad) == ref
    assert (np.diff(blobs["excess"]) <= 0).all() and (blobs["excess"] > 0).all()  # worst first
    assert sorted(map(tuple, np.sort(blobs["boundary"].reshape(-1, 2), axis=1).tolist())) == oracle.boundary_edges(tris)
    assert blobs["unused"].tolist() == oracle.unused_points(pts, tris) == [5]
    # The density grids count every point and every bad edge's midpoint.
    assert blobs["density_mesh"].sum() == len(pts) and blobs["density_bad"].sum() == len(bad)
    assert meta["density"]["rows"] * meta["density"]["cols"] == len(blobs["density_mesh"])
    assert "unused_points" in [f["code"] for f in meta["findings"]]
    assert meta["verdict"].startswith("not Delaunay") and meta["points"] == len(pts)


def test_page_is_self_contained(small):
    html = small[2].read_text()
    assert not re.search(r"https?://", html)  # nothing to fetch at view time
    assert not re.search(r"<script[^>]* src=|<link[^>]* rel=.?stylesheet|<img |@import|url\(", html)
    assert "/*DELCHECK_META*/" not in html and "<!--DELCHECK_BLOBS-->" not in html


def test_readme_states_the_size_of_the_javascript():
    from importlib import resources

    page = resources.files("delcheck").joinpath("report_template.html").read_text()
    scripts = re.findall(r"<script>(.*?)</script>", page, re.S)
    size_kb = sum(len(s.encode()) for s in scripts) / 1024
    stated = re.search(r"its JavaScript, delcheck's own, is ([\d.]+) KB", (ROOT / "README.md").read_text())
    assert stated, "README.md must state the size of the report's JavaScript"
    assert abs(float(stated.group(1)) - size_kb) < 1.0, f"README says {stated.group(1)} KB, it is {size_kb:.1f} KB"


def test_repaired_layer_is_the_new_edges(tmp_path):
    pytest.importorskip("delcheck._repair")
    pts, tris = meshgen.random_delaunay(60, 3)
    flipped = meshgen.perturbed(pts, tris, 6, 3)
    path = meshgen.write(tmp_path, pts, flipped, "obj")
    out = tmp_path / "r.html"
    assert CliRunner().invoke(main, ["plot", str(path), str(out), "--repaired"]).exit_code == 0
    got = {tuple(e) for e in np.sort(_blobs(out.read_text())["repaired"].reshape(-1, 2), axis=1).tolist()}
    delaunay_edges = set(oracle.interior_edges(meshgen.scipy_delaunay(pts)) + oracle.boundary_edges(tris))
    input_edges = set(oracle.interior_edges(flipped) + oracle.boundary_edges(flipped))
    assert got == delaunay_edges - input_edges and got


def test_cli_refuses_picture_options_for_html_and_bad_numbers(small, tmp_path):
    pts, tris, _ = small
    path = meshgen.write(tmp_path, pts, tris, "obj")
    for extra in (["--zoom"], ["--window", "0,0,1,1"], ["--edge", "0,1"], ["--star", "3"]):
        result = CliRunner().invoke(main, ["plot", str(path), str(tmp_path / "x.html"), *extra])
        assert result.exit_code == 2 and "HTML report" in result.output
    for extra in (["--window", "0,0,1"], ["--window", "a,0,1,1"], ["--edge", "1"]):
        result = CliRunner().invoke(main, ["plot", str(path), str(tmp_path / "x.png"), *extra])
        assert result.exit_code == 2
    result = CliRunner().invoke(main, ["plot", str(path), str(tmp_path / "x.png"), "--window", "1,0,0,1"])
    assert result.exit_code == 2 and "X0 < X1" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


# ------------------------------------------------------------------ in a real browser

_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1200,800",
    "--force-device-scale-factor=1",
]


def _browser_or_skip():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("selenium is not installed (pip install '.[test]')")
    binary = next((shutil.which(b) for b in ("chromium", "chromium-browser") if shutil.which(b)), None)
    driver = shutil.which("chromedriver")
    if binary is None or driver is None:
        pytest.skip("no headless browser: apt-get install chromium chromium-driver")
    options = webdriver.ChromeOptions()
    for flag in _FLAGS + [f"--user-data-dir={tempfile.mkdtemp(prefix='delcheck-chromium-')}"]:
        options.add_argument(flag)
    options.binary_location = binary
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    from selenium.common.exceptions import WebDriverException

    try:
        return webdriver.Chrome(service=Service(driver), options=options)
    except WebDriverException as exc:  # installed but cannot start here (no display libraries, ...)
        pytest.skip(f"headless Chromium does not start: {exc.msg or exc}".splitlines()[0])


@pytest.fixture(scope="module")
def browser():
    driver = _browser_or_skip()
    yield driver
    driver.quit()


def _open(browser, path):
    browser.get(path.as_uri())
    assert browser.execute_script("return !!(window.delcheck && window.delcheck.ready)")


def _settle(browser):
    from selenium.webdriver.support.ui import WebDriverWait

    WebDriverWait(browser, 10).until(lambda d: not d.execute_script("return window.delcheck.view().flying"))
    browser.execute_script("return new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def _canvas_rgba(browser) -> np.ndarray:
    """The canvas's pixels as an (h, w, 4) array, read from the page."""
    data = browser.execute_script(
        "const c = document.getElementById('view'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height);"
        "let s = ''; const u = d.data; for (let i = 0; i < u.length; i += 8192) "
        "s += String.fromCharCode.apply(null, u.subarray(i, i + 8192)); return [c.width, c.height, btoa(s)];"
    )
    w, h, b64 = data
    return np.frombuffer(base64.b64decode(b64), dtype=np.uint8).reshape(h, w, 4)


def _red(rgb: np.ndarray) -> np.ndarray:
    return (rgb[..., 0] > 170) & (rgb[..., 1] < 90) & (rgb[..., 2] < 90)


def test_page_loads_without_console_errors(browser, small):
    _open(browser, small[2])
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []
    assert browser.title.startswith("delcheck: ")
    assert browser.execute_script("return window.delcheck.view().lod") == "edges"
    rows = browser.find_elements("css selector", "#tbody tr")
    assert len(rows) == len(oracle.non_delaunay_edges(small[0], small[1]))


def test_canvas_draws_where_the_mesh_is(browser, small):
    pts, tris, out = small
    _open(browser, out)
    _settle(browser)
    rgba = _canvas_rgba(browser)
    drawn = rgba[..., 3] > 0
    used = np.unique(tris)
    hits = 0
    for v in used[:40]:
        x, y = browser.execute_script(f"return window.delcheck.toScreen({float(pts[v, 0])!r}, {float(pts[v, 1])!r})")
        x, y = int(round(x)), int(round(y))
        hits += bool(drawn[y - 1 : y + 2, x - 1 : x + 2].any())  # edges meet at every used vertex
    assert hits == min(40, len(used))
    # Outside the mesh's box nothing is drawn.
    x0, _ = browser.execute_script(f"return window.delcheck.toScreen({float(pts[:, 0].min())!r}, 0)")
    assert not drawn[:, : max(0, int(x0) - 3)].any()
    assert drawn.sum() > 0.02 * drawn.size


def test_clicking_the_first_row_flies_to_its_edge(browser, small):
    Image = pytest.importorskip("PIL.Image")  # Pillow comes with matplotlib

    from delcheck.check import verify

    pts, tris, out = small
    _open(browser, out)
    before = browser.execute_script("return window.delcheck.view()")
    browser.find_element("css selector", "#tbody tr").click()
    _settle(browser)
    after = browser.execute_script("return window.delcheck.view()")
    worst = max(verify(pts, tris).non_delaunay_edges, key=lambda r: r["angle_excess_deg"])
    i, j = worst["edge"]
    mid = (pts[i] + pts[j]) / 2
    assert after["cx"] == pytest.approx(mid[0], abs=1e-12) and after["cy"] == pytest.approx(mid[1], abs=1e-12)
    assert after["scale"] > before["scale"]
    size = browser.execute_script("const c = document.getElementById('view'); return [c.clientWidth, c.clientHeight]")
    for v in worst["edge"] + worst["opposite"]:  # the whole quadrilateral is in view
        x, y = browser.execute_script(f"return window.delcheck.toScreen({float(pts[v, 0])!r}, {float(pts[v, 1])!r})")
        assert 0 <= x <= size[0] and 0 <= y <= size[1]
    info = browser.find_element("id", "info").text
    assert f"edge ({i}, {j})" in info and all(str(v) in info for v in worst["opposite"])
    assert f"{worst['angle_excess_deg']:.6g}" in info
    # The screenshot shows the edge in red through the centre of the view.
    shot = np.asarray(Image.open(io.BytesIO(browser.get_screenshot_as_png())).convert("RGB"))
    rect = browser.execute_script(
        "const r = document.getElementById('view').getBoundingClientRect();return [r.left, r.top, r.width, r.height]"
    )
    cx, cy = int(rect[0] + rect[2] / 2), int(rect[1] + rect[3] / 2)
    assert _red(shot[cy - 3 : cy + 4, cx - 3 : cx + 4]).any()
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []


def test_search_and_layers(browser, small):
    from selenium.webdriver.common.keys import Keys

    pts, tris, out = small
    _open(browser, out)
    _settle(browser)
    red_before = _red(_canvas_rgba(browser)[..., :3]).sum()
    browser.find_element("css selector", '[data-layer="bad"]').click()
    _settle(browser)
    assert red_before > 50 and _red(_canvas_rgba(browser)[..., :3]).sum() == 0
    box = browser.find_element("id", "search")
    box.send_keys("17", Keys.ENTER)
    _settle(browser)
    view = browser.execute_script("return window.delcheck.view()")
    assert (view["cx"], view["cy"]) == pytest.approx(tuple(pts[17]), abs=1e-12)
    assert "vertex 17" in browser.find_element("id", "info").text
    box.clear()
    box.send_keys("triangle 3", Keys.ENTER)
    _settle(browser)
    view = browser.execute_script("return window.delcheck.view()")
    corners = pts[tris[3]]
    centre = (corners.min(axis=0) + corners.max(axis=0)) / 2
    assert (view["cx"], view["cy"]) == pytest.approx(tuple(centre), abs=1e-12)
    assert f"vertices {', '.join(map(str, tris[3]))}" in browser.find_element("id", "info").text


def test_level_of_detail_density_far_edges_close(browser, tmp_path):
    pts, tris = meshgen.random_delaunay(4000, 9)
    tris = meshgen.perturbed(pts, tris, 30, 9)
    path = meshgen.write(tmp_path, pts, tris, "ply")
    out = tmp_path / "big.html"
    assert CliRunner().invoke(main, ["plot", str(path), str(out)]).exit_code == 0
    # ?edges=N: at most N triangles drawn as edges (60000 by default), so 8k triangles are "many" here.
    browser.get(out.as_uri() + "?edges=1500")
    _settle(browser)
    assert browser.execute_script("return window.delcheck.view().lod") == "density"
    assert (_canvas_rgba(browser)[..., 3] > 0).mean() > 0.2  # the density image covers the mesh
    browser.find_element("css selector", "#tbody tr").click()
    _settle(browser)
    view = browser.execute_script("return window.delcheck.view()")
    assert view["lod"] == "edges" and 0 < view["drawnTriangles"] <= 1500


def test_an_invalid_mesh_report_lists_its_findings(browser, tmp_path):
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [3.0, 3.0]])
    tris = np.array([[0, 1, 2], [0, 1, 3]])  # folded: both triangles on one side of (0, 1)
    path = meshgen.write(tmp_path, pts, tris, "obj")
    out = tmp_path / "bad.html"
    assert CliRunner().invoke(main, ["plot", str(path), str(out)]).exit_code == 0
    meta = _meta(out.read_text())
    assert meta["verdict"] == "not a valid triangulation" and not meta["valid"]
    _open(browser, out)
    assert browser.find_element("id", "verdict").text == "not a valid triangulation"
    browser.find_element("id", "tab-findings").click()
    rows = browser.find_elements("css selector", "#tbody tr")
    assert [r.text.split()[1] for r in rows] == [f["code"] for f in meta["findings"]]
    first = next(k for k, f in enumerate(meta["findings"]) if f["vertices"] or f["triangles"])
    rows[first].click()
    _settle(browser)
    assert meta["findings"][first]["code"] in browser.find_element("id", "info").text
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []


def test_the_papers_method_in_the_report(browser, tmp_path):
    from delcheck.paper import verify_paper_file

    path = ROOT / "examples" / "non_delaunay.ply"
    out = tmp_path / "paper.html"
    assert CliRunner().invoke(main, ["plot", str(path), str(out), "--method", "paper"]).exit_code == 0
    rows = verify_paper_file(path).non_delaunay_edges
    bad = _blobs(out.read_text())["bad"].reshape(-1, 4).astype(np.int64)
    got = sorted((tuple(r[:2]), tuple(v for v in r[2:] if v != 0xFFFFFFFF)) for r in bad.tolist())
    assert got == sorted((tuple(r["edge"]), tuple(r["opposite"])) for r in rows)
    assert any(len(r["opposite"]) == 1 for r in rows)  # boundary edges: one opposite vertex
    assert _meta(out.read_text())["method"] == "paper"
    _open(browser, out)
    for tr in browser.find_elements("css selector", "#tbody tr")[:3]:
        tr.click()
        _settle(browser)
        assert "paper's method" in browser.find_element("id", "info").text
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []

"""``jsblin report 737 --condition V -o DIR`` (issue 17): one self-contained report.html that a
browser lays out and prints, with every figure decodable and the sections the issue lists.

The browser is Debian's headless ``chromium`` (``.ci/run`` installs it); the tests that need it
skip, saying so, only where it is not installed. The report is written once, by the command
line in a subprocess, for the whole module.
"""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest

# 6 s runs instead of 15 s keep the module's one command near 10 s; the sections do not depend on it
_ARGS = ["report", "737", "--condition", "V", "--duration", "6"]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """(report.html's text, its path, the command's stderr) of ``jsblin report 737 --condition V``
    (``--duration 6``)."""
    out = tmp_path_factory.mktemp("report")
    proc = subprocess.run([sys.executable, "-m", "jsblin", *_ARGS, "-o", str(out)], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    path = out / "report.html"
    return path.read_text(encoding="utf-8"), path, proc.stderr


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("headless chromium is not installed (Debian: apt-get install chromium; .ci/run installs it)")


def _run_chromium(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--disable-dev-shm-usage", "--no-first-run", *args], capture_output=True, text=True,
                          timeout=180)


class _Collector(HTMLParser):
    """The report's sections, tables (as lists of rows of cell text), and image sources."""

    def __init__(self):
        super().__init__()
        self.sections, self.images, self.links, self.scripts = [], [], [], 0
        self.tables: list[list[list[str]]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.sections.append(a.get("id"))
        elif tag == "img":
            self.images.append(a.get("src", ""))
        elif tag in ("link", "iframe", "object", "embed") or (tag in ("a",) and a.get("href", "").startswith("http")):
            self.links.append(tag)
        elif tag == "script":
            self.scripts += 1
        elif tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append(" ".join("".join(self._cell).split()))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _parsed(text: str) -> _Collector:
    c = _Collector()
    c.feed(text)
    return c


def test_report_is_self_contained_with_every_section(written):
    """report.html holds the six sections in the issue's order, embeds every figure as a data URI
    (no script, no link, no http(s) address: readable offline), and its figures are PNGs that
    decode (PIL) to pictures that are not blank: at least the s-plane map and the validation."""
    from PIL import Image

    text, _, _ = written
    c = _parsed(text)
    assert c.sections == ["condition", "trim", "matrices", "modes", "validation", "provenance"]
    assert c.scripts == 0 and c.links == [] and not re.search(r"(src|href)=\"https?:", text)
    assert len(c.images) >= 2
    for src in c.images:
        head, _, data = src.partition(",")
        assert head == "data:image/png;base64"
        im = Image.open(io.BytesIO(base64.b64decode(data)))
        im.load()
        pixels = np.asarray(im.convert("L"), dtype=float)
        assert im.width > 400 and im.height > 300 and pixels.std() > 10.0


def test_report_content_matches_the_seed_and_the_warnings(written):
    """The condition table flags the calibrated airspeed: TM-78710 Table VI's 403 kt against the
    424 kt that Mach 0.90 is at 6096 m (README: jsblin holds Mach), within 0.5 kt; the 9 x 9 A and
    9 x 5 B are there with their labels; every error warning the command printed on stderr is in
    the report, and the entries they name are marked; the modes have MIL-F-8785C levels and
    the validation a verdict per axis."""
    text, _, stderr = written
    c = _parsed(text)
    cond = {r[0]: r for r in c.tables[0]}
    vc = cond["calibrated airspeed"]
    assert float(vc[2]) == 403.0 and abs(float(vc[3]) - 424.0) < 0.5 and float(vc[4]) > 20.0
    assert cond["Mach"][4] == "" and cond["altitude"][4] == ""
    a_table = next(t for t in c.tables if t[1][0] == "u_dot" and len(t[0]) == 10)
    b_table = next(t for t in c.tables if t[1][0] == "u_dot" and len(t[0]) == 6)
    assert [r[0] for r in a_table[1:]] == [f"{s}_dot" for s in ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")]
    assert [h.split("[")[0].strip() for h in b_table[0][1:]] == ["thrust", "elevator", "aileron", "rudder", "speedbrake"]
    warnings = [line[len("warning: "):line.index(" (the linear model")] for line in stderr.splitlines()
                if line.startswith("warning: ")]
    assert warnings, "condition V has the kink in v (README)"
    import html

    for w in warnings:
        assert html.escape(w, quote=True) in text
    assert text.count("class=\"warn\">") == len(warnings) + 1  # + the legend's sample
    quality = next(t for t in c.tables if t[0][:2] == ["mode", "criterion"])
    assert {r[0] for r in quality[1:]} >= {"short_period", "phugoid", "dutch_roll", "roll", "spiral"}
    assert all(r[4] in ("1", "2", "3", "none") for r in quality[1:])
    val = next(t for t in c.tables if t[0][:2] == ["axis", "input"])
    assert [r[0] for r in val[1:]] == ["elevator", "aileron", "rudder", "throttle"]
    assert all(r[-1] in ("pass", "fail", "not linearizable", "not flown") for r in val[1:])


@pytest.mark.slow  # three browser runs: about 10 s alone, 25 s under load
def test_chromium_lays_out_every_figure_and_prints(written, tmp_path):
    """Headless Chromium loads the report (with a probe script appended to a copy) and every
    image is decoded by the browser (naturalWidth > 0), nothing overflows a 1200 px window
    sideways, every section has height; the screenshot is not blank; printing to PDF gives
    between 2 and 30 A4 pages."""
    text, path, _ = written
    probe = ("<script>window.addEventListener('load', () => { const r = {images: [...document.images].map(i => "
             "[i.complete, i.naturalWidth, i.naturalHeight, i.getBoundingClientRect().width]), "
             "scroll: document.documentElement.scrollWidth, inner: window.innerWidth, "
             "sections: [...document.querySelectorAll('section')].map(s => s.getBoundingClientRect().height)}; "
             "const p = document.createElement('pre'); p.id = 'jsblin-probe'; p.textContent = JSON.stringify(r); "
             "document.body.appendChild(p); });</script>")
    probed = tmp_path / "probed.html"
    probed.write_text(text.replace("</body>", probe + "</body>"), encoding="utf-8")
    dom = _run_chromium("--window-size=1200,900", "--virtual-time-budget=3000", "--dump-dom", probed.as_uri())
    found = re.search(r"<pre id=\"jsblin-probe\">(.*?)</pre>", dom.stdout, re.S)
    assert found, dom.stderr[-2000:]
    import html

    r = json.loads(html.unescape(found.group(1)))
    assert len(r["images"]) == len(_parsed(text).images) >= 2
    assert all(done and w > 400 and h > 300 and shown > 300 for done, w, h, shown in r["images"]), r["images"]
    assert r["scroll"] <= r["inner"], r
    assert len(r["sections"]) == 6 and min(r["sections"]) > 50
    shot = tmp_path / "shot.png"
    _run_chromium("--window-size=1200,2400", f"--screenshot={shot}", path.as_uri())
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert pixels.shape == (2400, 1200) and pixels.std() > 10.0 and (pixels < 128).mean() > 0.01
    pdf = tmp_path / "report.pdf"
    _run_chromium("--no-pdf-header-footer", f"--print-to-pdf={pdf}", path.as_uri())
    pages = len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes()))
    assert 2 <= pages <= 30, pages


@pytest.mark.parametrize("argv, message", [
    (["report", "737", "-o", "{out}"], "no flight condition: give --altitude-ft H"),
    (["report", "737", "--condition", "V", "--duration", "1", "-o", "{out}"], "--duration must be more than 2 s"),
    (["report", "737", "--condition", "V"], "the following arguments are required: -o/--output"),
    (["report", "737", "--condition", "XI", "-o", "{out}"], "XI"),
])
def test_report_bad_input_is_one_line_and_writes_nothing(argv, message, tmp_path, run_cli):
    """Bad flags: exit status 2, one line on stderr naming the flag and what is allowed, no directory
    written (DESIGN.md's CLI contract)."""
    out = tmp_path / "out"
    status, _, err = run_cli([a.replace("{out}", str(out)) for a in argv])
    assert status == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()

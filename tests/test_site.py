"""``vbic-demo site`` read back without a browser: every link and image of every page is a file of the site
(relative, nothing from outside), the parameter table states the preset file's values, the eq. 14 read-outs
are those of the totals (ω_n = √(K/M), ζ = B / (2√(KM)), the static balance K_e dX = K_o (d − dX − r)),
the CSV keeps ≥ 100 rows per simulated second of every case, each replay is the opening case's recording,
and the sizes are within budget (the whole site ≤ 40 MB, so each page ≤ 40 MB / the number of presets).
Bad input is one line and status 2, with nothing written."""

import csv
import html
import math
import re
import tomllib
from html.parser import HTMLParser

import pytest
from test_cli import vbic

from vbic_demo.scenario.resources import preset_names, presets_dir

import recordings

PRESETS = ("fig4", "fig9")
MB = 1_000_000

pytestmark = pytest.mark.xdist_group("site")  # one process: the site is built once, not once per process


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    done = vbic(out.parent, "site", "--out", str(out), *PRESETS)
    assert done.returncode == 0, done.stderr
    return out, done.stdout


class Page(HTMLParser):
    """The links (href), sources (src) and table cells of a page."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.refs: list[str] = []
        self.tables: list[list[list[str]]] = []
        self._cell: list[str] | None = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.refs += [v for k, v in attrs if k in ("href", "src") and v is not None]
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _page(site, name: str) -> Page:
    return Page((site[0] / name).read_text(encoding="utf-8"))


def test_a_progress_line_per_page_and_an_index_of_every_preset(site):
    out, stdout = site
    lines = stdout.splitlines()
    assert sorted(re.match(r"\[\d/2\] (\S+)\.html:", line).group(1) for line in lines[:2]) == sorted(PRESETS)
    index = _page(site, "index.html")
    for name in PRESETS:
        assert f"{name}.html" in index.refs and f"{name}-thumb.png" in index.refs
        title = tomllib.loads((presets_dir() / f"{name}.toml").read_text())["title"]
        assert html.escape(title) in (out / "index.html").read_text()


def test_every_link_and_image_is_a_file_of_the_site(site):
    out, _ = site
    for page in out.glob("*.html"):
        if page.name.endswith("-replay.html"):
            continue
        for ref in _page(site, page.name).refs:
            assert not re.match(r"[a-z]+:|//|/", ref), f"{page.name}: {ref} is not relative"
            assert (out / ref).is_file(), f"{page.name}: {ref} is missing"
    for page in out.glob("*-replay.html"):  # viser's player: its scripts and styles inline, nothing fetched
        text = page.read_text()
        assert not re.search(r"""(src|href)=["']?(https?:)?//""", text)
        assert '<link rel="stylesheet" href' not in text


def test_the_parameter_table_states_the_preset_file(site):
    raw = tomllib.loads((presets_dir() / "fig4.toml").read_text())
    table = _page(site, "fig4.html").tables[0]
    assert table[0] == ["case", "M_e kg", "B_e N s/m", "K_e N/m", "M_o kg", "B_o N s/m", "K_o N/m", "r m", "φ deg"]
    rows = {row[0]: row for row in table[1:]}
    assert set(rows) == {s["label"] for s in raw["sweep"]}
    show = lambda v: "[" + ", ".join(f"{x:g}" for x in v) + "]"  # noqa: E731
    for sweep in raw["sweep"]:
        k_o = sweep.get("virtual.K", raw["virtual"]["K"])
        expected = [raw["endpoint"]["M"], raw["endpoint"]["B"], raw["endpoint"]["K"], raw["virtual"]["M"]]
        expected += [raw["virtual"]["B"], k_o]
        assert rows[sweep["label"]][1:7] == [show(v) for v in expected]
        assert float(rows[sweep["label"]][7]) == raw["virtual"]["r"]


def test_the_eq14_read_outs_follow_from_the_totals(site):
    raw = tomllib.loads((presets_dir() / "fig4.toml").read_text())
    rows = _page(site, "fig4.html").tables[1][1:]
    m = raw["endpoint"]["M"][0] + raw["virtual"]["M"][0]
    b = raw["endpoint"]["B"][0] + raw["virtual"]["B"][0]
    for label, k_o in (("K_o = 0 N/m", 0.0), ("K_o = 50 N/m", 50.0), ("K_o = 100 N/m", 100.0)):
        (i,) = [i for i, row in enumerate(rows) if row[0] == label]
        k = raw["endpoint"]["K"][0] + k_o
        for row in rows[i : i + 2]:  # x and y
            # shown to 3 significant digits: within half a unit of the third
            assert [float(c) for c in row[2:5]] == pytest.approx([m, b, k], rel=5e-3)
            assert float(row[5]) == pytest.approx(math.sqrt(k / m), rel=5e-3)
            assert float(row[6]) == pytest.approx(b / (2 * math.sqrt(k * m)), rel=5e-3)
            assert row[7] == "–"  # a moving object: no static balance
    # Fig. 9: the LED fixed 0.2 m along y, r = 0.3 m: dX_y = K_o (d − r) / (K_e + K_o) = 400 · (−0.1) / 800 = −50 mm
    raw9 = tomllib.loads((presets_dir() / "fig9.toml").read_text())
    d, r = raw9["object"]["position"][1], raw9["virtual"]["r"]
    k_e, k_o = raw9["endpoint"]["K"][1], raw9["virtual"]["K"][1]
    for row in _page(site, "fig9.html").tables[1][1:]:
        if row[1] == "y":
            assert float(row[7]) == pytest.approx(1e3 * k_o * (d - r) / (k_e + k_o), abs=0.05)
        else:
            assert float(row[7]) == pytest.approx(0.0, abs=0.05)


def test_the_csv_keeps_every_case_at_100_rows_per_second_or_more(site):
    out, _ = site
    raw = tomllib.loads((presets_dir() / "fig9.toml").read_text())
    with open(out / "fig9.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert sorted({row["label"] for row in rows}) == sorted(s["label"] for s in raw["sweep"])
    for label in {row["label"] for row in rows}:
        t = [float(row["t"]) for row in rows if row["label"] == label]
        steps = [b - a for a, b in zip(t, t[1:])]
        assert max(steps) <= 0.01 + 1e-9 and t[0] == 0.0
        assert t[-1] == pytest.approx(raw["duration"], abs=max(steps))


def test_each_replay_is_its_opening_case_and_plays_in_simulated_time(site):
    out, _ = site
    raw = tomllib.loads((presets_dir() / "fig4.toml").read_text())
    data = recordings.read(recordings.embedded((out / "fig4-replay.html").read_text()))
    assert abs(data["durationSeconds"] - raw["duration"]) <= 1 / 30 + raw["dt"]
    title = re.search(r"<title>(.*?)</title>", (out / "fig4-replay.html").read_text()).group(1)
    assert title.endswith(html.escape(raw["app"]["case"]))


def test_sizes_are_within_budget(site):
    out, _ = site
    budget = 40 * MB / len(preset_names())  # the whole site of every preset within 40 MB
    for name in PRESETS:
        page = sum(f.stat().st_size for f in out.glob(f"{name}*") if f.is_file())
        assert page <= budget, f"{name}: {page / MB:.1f} MB > {budget / MB:.1f} MB"
        assert (out / f"{name}-replay.html").stat().st_size <= 4 * MB


@pytest.mark.parametrize(
    "args, names",
    [
        (["nope", "--out", "site"], "nope"),
        (["fig4", "--jobs", "0", "--out", "site"], "--jobs"),
        (["fig4"], "--out"),
        (["fig4", "--out", "a_file"], "--out"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, args, names):
    (tmp_path / "a_file").write_text("")
    done = vbic(tmp_path, "site", *args)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and names in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]  # nothing written


def test_an_out_that_cannot_be_made_is_named(tmp_path):
    (tmp_path / "a_file").write_text("")
    done = vbic(tmp_path, "site", "contact", "--out", "a_file/site")
    assert done.returncode == 2 and "--out" in done.stderr and len(done.stderr.strip().splitlines()) == 1

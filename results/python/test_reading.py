"""The results files as an analyst reads them: pandas, default options.

Every kind of results file is made by the `lockbox` binary (the shipped sweeps, a fit, a
recovery, a replay, a report), loaded with `pandas.read_csv(path)` and checked against the
dtype tables of docs/results-format.md, parsed from the page so that the page and the files
cannot drift apart. The configuration column is compared with the engine's own reading of it
(`lockbox configs`), and docs/analysis.md is run on the reference sweep and compared with the
report's table.

Run by .ci/run: `LOCKBOX=target/release/lockbox python -m pytest results/python`. With
`LOCKBOX_CI_OUT=out`, the fit and recovery folders that .ci/run already made
(`out/ci-fit`, `out/ci-recovery`) are read instead of made again.
"""

import contextlib
import csv
import html.parser
import io
import math
import os
import re
import subprocess
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs"
LOCKBOX = os.environ.get("LOCKBOX", str(REPO / "target" / "release" / "lockbox"))
CI_OUT = os.environ.get("LOCKBOX_CI_OUT")

# The shipped sweeps, each run with one trial per cell, with --trace and --trace-belief, so
# every kind of steps, trials, decisions and beliefs file they write is read: plain, with a
# belief-model axis (`model` column: study), with parent sets (multi-parent), with script
# strategies and score components (reference-scripts). The ablation sweep writes the same kinds
# as study (a model axis) at 42,000 trials, so it is left out; the reference sweep runs whole
# (for docs/analysis.md).
SWEEPS = ["quick", "multi-parent", "reference-alpha-0.7", "reference-scripts", "study"]


def lockbox(*args, cwd=REPO):
    """Runs the binary; its stdout, or the test fails with its stderr."""
    done = subprocess.run([LOCKBOX, *args], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, f"lockbox {' '.join(args)}:\n{done.stderr}"
    return done.stdout


def sweep_copy(name, into):
    """scripts/<name>.toml with one trial per cell and its paths made absolute."""
    text = (REPO / "scripts" / f"{name}.toml").read_text()
    text = text.replace('"../', f'"{REPO}/')
    text = re.sub(r"(?m)^trials = .*$", "trials = 1", text)
    path = into / f"{name}.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="session")
def made(tmp_path_factory):
    """Every results folder, by name: the sweeps, `reference` (with its report), `fit`,
    `recovery` and `replay`."""
    root = tmp_path_factory.mktemp("results")
    folders = {}
    for name in SWEEPS:
        out = root / name
        lockbox("sweep", str(sweep_copy(name, root)), "--out", str(out), "--trace", "--trace-belief")
        folders[name] = out
    folders["reference"] = root / "reference"
    lockbox("sweep", "scripts/reference.toml", "--out", str(folders["reference"]))
    lockbox("report", str(folders["reference"]))
    folders["compare"] = root / "compare"
    folders["compare"].mkdir()
    lockbox(
        "compare", str(folders["reference"]), "maxce", "expert", "--csv",
        str(folders["compare"] / "compare.csv"),
    )
    folders["replay"] = root / "replay"
    lockbox(
        "replay", "data/synthetic/robot-maxce-uniform.csv", "--lockbox", "lockboxes/robot.toml",
        "--out", str(folders["replay"]),
    )
    ci = Path(CI_OUT) if CI_OUT else None
    if ci and (ci / "ci-fit" / "fits.csv").is_file():
        folders["fit"] = ci / "ci-fit"
    else:
        folders["fit"] = root / "fit"
        lockbox(
            "fit", "data/synthetic/robot-maxce-uniform.csv", "--lockbox", "lockboxes/robot.toml",
            "--candidates", "data/synthetic/candidates.toml", "--per-subject",
            "--out", str(folders["fit"]),
        )
    if ci and (ci / "ci-recovery" / "recovery.csv").is_file():
        folders["recovery"] = ci / "ci-recovery"
    else:
        folders["recovery"] = root / "recovery"
        study = (REPO / "scripts" / "recovery.toml").read_text()
        study = re.sub(r"(?m)^subjects = .*$", "subjects = 3", study).replace('"../', f'"{REPO}/')
        (root / "recovery.toml").write_text(study)
        lockbox("fit", "--recover", str(root / "recovery.toml"), "--out", str(folders["recovery"]))
    return folders


def dtype_tables():
    """docs/results-format.md's "Column types" tables: {file name: {column: dtype cell}}."""
    text = (DOCS / "results-format.md").read_text()
    section = text.split("## Column types as pandas and R read them", 1)[1]
    tables = {}
    for part in re.split(r"(?m)^### ", section)[1:]:
        heading, _, body = part.partition("\n")
        name = re.search(r"`([^`]+)`", heading).group(1).split("/")[-1]
        rows = re.findall(r"(?m)^\| `([a-z_]+)` \| (`[^|]+`) \| [^|]+ \|$", body)
        assert rows, f"no dtype rows under {heading}"
        tables[name] = dict(rows)
    return tables


CELL = re.compile(r"`(?P<options>[a-z0-9]+(?: or [a-z0-9]+)*)(?: \((?P<empty>[a-z0-9]+) with empties\))?`")


def allowed_dtypes(cell, series):
    """The dtypes the page allows for `series` (see the rules above the page's tables)."""
    m = CELL.fullmatch(cell)
    assert m, f"unreadable dtype cell {cell}"
    missing = int(series.isna().sum())
    if missing == len(series):
        return {"float64"}  # every field empty
    if missing and m.group("empty"):
        return {m.group("empty")}
    allowed = set(m.group("options").split(" or "))
    if "float64" in allowed and not missing and (series == series.round()).all():
        allowed.add("int64")  # a float column whose every value is whole
    return allowed


def results_files(made):
    """Every CSV file of every folder, with its name."""
    files = []
    for folder in made.values():
        files += sorted(folder.glob("*.csv"))
        files += sorted(folder.glob("report/*.csv"))
    return files


def test_the_dtype_tables_cover_every_file_kind(made):
    kinds = {path.name for path in results_files(made)}
    expected = {
        "steps.csv", "trials.csv", "decisions.csv", "beliefs.csv", "fits.csv", "choices.csv",
        "subjects.csv", "groups.csv", "recovery.csv", "confusion.csv", "summary.csv", "comparison.csv",
        "profiles.csv", "compare.csv",
    }
    assert kinds == expected
    assert set(dtype_tables()) == expected


def test_every_column_reads_with_the_documented_dtype(made):
    tables = dtype_tables()
    checked = 0
    for path in results_files(made):
        frame = pd.read_csv(path)
        table = tables[path.name]
        documented = [c for c in table if c in frame.columns]
        assert list(frame.columns) == documented, f"{path}: columns not as documented"
        assert set(table) - set(frame.columns) <= {"model"}, f"{path}: documented columns missing"
        for column in frame.columns:
            got = str(frame[column].dtype)
            allowed = allowed_dtypes(table[column], frame[column])
            assert got in allowed, f"{path} {column}: {got}, docs say {table[column]}"
            checked += 1
    assert checked > 300


def test_values_keep_their_meaning(made):
    for name in ["quick", "multi-parent", "study", "reference", "replay"]:
        steps = pd.read_csv(made[name] / "steps.csv")
        trials = pd.read_csv(made[name] / "trials.csv")
        joints = steps["lockbox"].map(trials.drop_duplicates("lockbox").set_index("lockbox")["joints"])
        configs = steps["config_before"]
        acted = steps["step"] > 0
        # A configuration is text: `c`, then one bit per joint of its box, and only at t = 0 missing.
        assert configs[~acted].isna().all() and configs[acted].notna().all()
        for config, n in zip(configs[acted], joints[acted]):
            assert re.fullmatch(f"c[01]{{{n}}}", config), (name, config, n)
        for column in ["observed", "moved", "truly_locked"]:
            values = set(steps.loc[acted, column].dropna().map(type))
            assert values <= {bool}, (name, column, values)
        assert steps.loc[acted, "moved"].notna().all()
        # Between two rows of a trial only the joint acted on can change: the bits compare
        # as text, position by position.
        trial = (steps["step"] > 1) & acted
        before, now, joint = configs.shift(1)[trial], configs[trial], steps["joint"].shift(1)[trial]
        for a, b, j in zip(before, now, joint):
            changed = [k for k, (x, y) in enumerate(zip(a[1:], b[1:])) if x != y]
            assert changed in ([], [int(j)]), (name, a, b, j)
        assert steps["map"].notna().all()
    decisions = pd.read_csv(made["quick"] / "decisions.csv")
    assert decisions["chosen"].dtype == bool and decisions["chosen"].any()
    fits = pd.read_csv(made["fit"] / "fits.csv")
    # `best` marks the rank-1 rows: one per scope, or the candidates tied first.
    assert (fits["best"] == (fits["rank"] == 1)).all()
    assert fits.groupby(["scope", "subject"], dropna=False)["best"].sum().ge(1).all()


def test_infinities_are_read_as_infinite():
    # The spelling the engine writes (lockbox_results::codec), and the older `inf`.
    frame = pd.read_csv(io.StringIO("x,y\nInf,-Inf\ninf,1.5\n"))
    assert list(frame.dtypes.map(str)) == ["float64", "float64"]
    assert frame["x"].tolist() == [math.inf, math.inf]
    assert frame["y"].tolist()[0] == -math.inf


def test_the_report_table_spells_never_opened_as_an_infinite_median(made):
    # The reference sweep's random strategy opens the box in fewer than half its trials.
    summary = pd.read_csv(made["reference"] / "report" / "summary.csv")
    assert summary["median_steps_to_open"].dtype == "float64"
    never = summary[summary["median_steps_to_open"] == math.inf]
    assert "random" in set(never["strategy"])
    assert (never["success_rate"] <= 0.5).all()


def test_configurations_round_trip_through_the_engine(made):
    for name in ["quick", "multi-parent", "study", "replay"]:
        path = made[name] / "steps.csv"
        pandas_read = pd.read_csv(path)["config_before"]
        engine_read = list(csv.DictReader(io.StringIO(lockbox("configs", str(path)))))
        assert len(engine_read) == len(pandas_read)
        for i, (ours, theirs) in enumerate(zip(pandas_read, engine_read)):
            assert int(theirs["line"]) == i + 2
            if pd.isna(ours):
                assert theirs["config_before"] == "" and theirs["open"] == ""
                continue
            assert ours == theirs["config_before"], (path, i)
            open_joints = [str(j) for j, bit in enumerate(ours[1:]) if bit == "1"]
            assert (";".join(open_joints) or "none") == theirs["open"], (path, i)


def analysis_output(results):
    """Runs docs/analysis.md's Python blocks on `results`; its namespace and printed text."""
    text = (DOCS / "analysis.md").read_text()
    code = "\n".join(re.findall(r"```python\n(.*?)```", text, re.S))
    code = code.replace('results = "out/reference"', f"results = {str(results)!r}")
    namespace, printed = {}, io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(code, namespace)
    return namespace, printed.getvalue()


class Cells(html.parser.HTMLParser):
    """The text of the `<td>` cells of an HTML fragment, row by row (rows without any left out)."""

    def __init__(self):
        super().__init__()
        self.rows, self.cell = [], None

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        elif tag == "td":
            self.cell = ""

    def handle_endtag(self, tag):
        if tag == "td":
            self.rows[-1].append(" ".join(self.cell.split()))
            self.cell = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data


def first_table_rows(page):
    """The strategy rows of the page's first table (the summary of all lockboxes)."""
    table = re.search(r'<table class="summary">.*?</table>', page, re.S).group(0)
    cells = Cells()
    cells.feed(table)
    return [row for row in cells.rows if row]


def test_the_worked_analysis_recomputes_the_report_table(made):
    results = made["reference"]
    namespace, printed = analysis_output(results)
    table = namespace["table"].reset_index()
    report = pd.read_csv(results / "report" / "summary.csv")
    assert list(table["prior"]) == list(report["prior"])
    assert list(table["strategy"]) == list(report["strategy"])
    assert list(table["trials"]) == list(report["trials"])
    assert list(table["solved"]) == list(report["solved"])
    for column in ["success_rate", "median_steps_to_open", "final_kl_truth", "final_correct", "final_classified"]:
        for ours, theirs in zip(table[column], report[column]):
            assert ours == pytest.approx(theirs, rel=1e-12), column

    # To the digits the page prints: the analysis' own printing against the page's cells.
    strategy_rows = first_table_rows((results / "report" / "index.html").read_text())
    shown = namespace["shown"].reset_index()
    assert len(strategy_rows) == len(shown)
    for cells, (_, ours) in zip(strategy_rows, shown.iterrows()):
        name, trials, success, median, kl, correct, classified = cells
        # Each cell's number, before its interval ("8 [7–9]", "1.81 ±0.10").
        number = lambda cell: cell.replace(" (bound)", "").split(" [")[0].split(" ±")[0]
        assert name == ours["strategy"]
        assert trials == str(ours["trials"])
        assert success.split()[0] == ours["success"]
        assert number(median) == ours["median steps"]
        assert tuple(map(number, (kl, correct, classified))) == (ours["final KL"], ours["correct"], ours["classified"])

    # The page shows what the code prints.
    text = (DOCS / "analysis.md").read_text()
    shown_blocks = re.findall(r"```text\n(.*?)```", text, re.S)
    strip = lambda block: [line.rstrip() for line in block.strip("\n").splitlines()]
    assert strip(printed) == strip(shown_blocks[0]) + strip(shown_blocks[1])

    # The curve's last step is the table's final KL (steps.csv at t = T is trials.csv's final_).
    curve = namespace["curve"]
    last = curve[curve.columns.max()].reset_index(drop=True)
    assert namespace["left_out"].sum() == 0
    for ours, theirs in zip(last, table["final_kl_truth"]):
        assert ours == pytest.approx(theirs, rel=1e-12)

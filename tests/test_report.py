"""The validation report built in-process from small case sets, through the real pipeline."""

from __future__ import annotations

import base64
import json
import math
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from fem_tether.report import build_report

CONTRACT_FIELDS = {"case", "name", "kind", "value", "reference", "rel_error", "tolerance", "passed"}

ROTATING = """
[case]
name = "small-rotating"
analyses = ["modal"]

[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6

[tension]
model = "rotating"
spin_rate = 0.2
end_mass = 50.0

[solver]
modes = 3
"""

# Orbiting far below the equilibrium rate: gravity pulls the upper mass down onto the
# tether, which would be compressed (slack): no string solution, exit 3.


def _write(directory: Path, name: str, text: str) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def good_report(tmp_path_factory, small_taut):
    root = tmp_path_factory.mktemp("report")
    paths = [_write(root / "in", "taut", small_taut), _write(root / "in", "rotating", ROTATING)]
    outcome = build_report(paths, root / "out", progress=False, jobs=2)
    return outcome, root / "out"


def test_profile_says_where_the_time_went(good_report):
    # two cases and the four studies of the sections went through the worker pool
    outcome, _ = good_report
    profile = outcome.profile
    cases = {c["name"]: c for c in profile["cases"]}
    assert set(cases) == {"small-taut", "small-rotating"}
    for case in cases.values():
        assert case["cpu"] > 0 and case["solve"] > 0 and case["write"] > 0
        assert case["wall"] >= case["solve"] + case["write"]
        assert case["figures"] > 0 and "modal" in case["analyses"]
    studies = {f"study {name}" for name in ("verification", "perturbation", "exudyn", "flow")}
    assert studies <= set(profile["order"])
    assert sum(w["jobs"] for w in profile["workers"]) == len(profile["order"]) == 6
    parts = {p["part"] for p in profile["phases"]}
    assert {"cases: solve (sum over workers)", "section perturbation (this process)"} <= parts


class _HtmlCheck(HTMLParser):
    """Balanced tags, every <img> a data URI, no external references."""

    VOID = {"meta", "img", "br", "hr", "link", "input", "source", "wbr"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.errors: list[str] = []
        self.images: list[str] = []
        self.tags: set[str] = set()

    def handle_starttag(self, tag, attrs):
        self.tags.add(tag)
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs.get("src") or "")
        for key in ("href", "src"):
            value = attrs.get(key) or ""
            if key in attrs and not (value.startswith("#") or value.startswith("data:")):
                self.errors.append(f"<{tag} {key}={value[:40]!r}> is not embedded")
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in self.VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> does not close {self.stack[-1:] or 'anything'}")
        else:
            self.stack.pop()


def test_report_builds_and_passes(good_report):
    outcome, out = good_report
    assert outcome.exit_code == 0, [c for c in outcome.checks if not c["passed"]]
    for path in (outcome.summary_path, outcome.html_path, outcome.md_path):
        assert path.is_file() and path.parent == out
    assert (out / "cases" / "small-taut" / "results.json").is_file()
    assert outcome.seconds > 0.0  # recorded; speed is measured by benchmarks/, not here


def test_summary_json_matches_contract_and_case_results(good_report):
    outcome, out = good_report
    summary = json.loads(outcome.summary_path.read_text(encoding="utf-8"))
    assert list(summary) == ["checks", "not_verified"]
    entries = summary["checks"]
    assert entries == list(outcome.checks)
    assert summary["not_verified"] == list(outcome.not_verified)
    for e in entries:
        assert CONTRACT_FIELDS <= set(e), e
        assert e["kind"] in ("verification", "consistency", "comparison")
        assert isinstance(e["passed"], bool)
        for key in ("value", "reference", "rel_error", "tolerance"):
            assert isinstance(e[key], float) and math.isfinite(e[key]), (key, e)
    for name in ("small-taut", "small-rotating"):
        results = json.loads((out / "cases" / name / "results.json").read_text("utf-8"))
        own = [{k: v for k, v in e.items() if k != "case"} for e in entries if e["case"] == name]
        assert own == results["checks"]
        assert own, f"case {name} has no checks"
    # the verification section's own, validation-wide checks
    convergence = [e for e in entries if e["case"] == "verification"]
    assert any(e["name"].endswith("observed_order") for e in convergence)
    assert all(e["passed"] for e in convergence)


def test_index_html_is_valid_and_self_contained(good_report):
    outcome, _ = good_report
    text = outcome.html_path.read_text(encoding="utf-8")
    check = _HtmlCheck()
    check.feed(text)
    check.close()
    assert check.errors == []
    assert check.stack == [], f"unclosed tags {check.stack}"
    assert {"html", "head", "body", "table", "img", "style"} <= check.tags
    assert "<script" not in text.lower()
    assert len(check.images) >= 2
    for src in check.images:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    without_data = re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", text)
    assert "http" not in without_data.lower()
    assert "PASS" in text


def test_report_md_links_figures_beside_it(good_report):
    outcome, out = good_report
    md = outcome.md_path.read_text(encoding="utf-8")
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert links, "no figures in report.md"
    for link in links:
        assert not link.startswith(("/", "http")), link
        assert (out / link).is_file(), link
    for title in (
        "## Summary",
        "## Verification against exact solutions",
        "## Errata",
        "## Assumptions and limits",
        "## Provenance",
    ):
        assert title in md
    order = [
        "## Summary",
        "## Verification",
        "## Section II",
        "## Section III",
        "## Exudyn",
        "## Errata",
        "## Assumptions",
        "## Provenance",
        "## Appendix: cases",
    ]
    positions = [md.index("\n" + title) for title in order]
    assert positions == sorted(positions)


def test_impossible_tolerance_fails_the_report_and_shows_fail(good_report, tmp_path, small_taut):
    outcome, out = good_report
    results = json.loads((out / "cases" / "small-taut" / "results.json").read_text("utf-8"))
    target = next(
        c for c in results["checks"] if c["kind"] == "verification" and c["rel_error"] > 0
    )
    failing = small_taut + f'\n[tolerances]\n"{target["name"]}" = 1e-300\n'
    path = _write(tmp_path / "in", "taut", failing)
    bad = build_report([path], tmp_path / "out", progress=False, sections=())
    assert bad.exit_code == 1
    entry = next(e for e in bad.checks if e["case"] == "small-taut" and e["name"] == target["name"])
    assert entry["passed"] is False and entry["tolerance"] == 1e-300
    html = bad.html_path.read_text(encoding="utf-8")
    md = bad.md_path.read_text(encoding="utf-8")
    assert '<td class="fail">FAIL</td>' in html
    assert "**FAIL**" in md and f"`{target['name']}`" in md


def test_bad_case_file_wins_with_exit_2_and_progress_lines(
    tmp_path, capsys, small_taut, orbit_at_rate
):
    good = _write(tmp_path / "in", "taut", small_taut)
    bad = _write(tmp_path / "in", "broken", small_taut.replace("value = 60.0", 'value = "sixty"'))
    slack = _write(tmp_path / "in", "slack", orbit_at_rate("slack-orbit", 1.0e-4))
    outcome = build_report([good, bad, slack], tmp_path / "out", progress=None, sections=())
    assert outcome.exit_code == 2
    err = capsys.readouterr().err
    assert "] small-taut: exit 0 in" in err
    assert "] broken: exit 2 in" in err
    assert "] slack-orbit: exit 3 in" in err
    assert "[3/3]" in err
    assert "total time" in err
    md = outcome.md_path.read_text(encoding="utf-8")
    assert "broken.toml" in md and "bad input" in md
    assert "no solution (exit 3)" in md
    only_slack = build_report([slack], tmp_path / "out3", progress=False, sections=())
    assert only_slack.exit_code == 3
    assert all(e["case"] != "broken" for e in outcome.checks)


def test_raising_section_is_shown_and_fails(tmp_path, monkeypatch, small_taut):
    from fem_tether.report.sections import flow

    def build(results, figure_dir):
        raise ZeroDivisionError("deliberate failure of a test section")

    monkeypatch.setattr(flow, "build", build)
    path = _write(tmp_path / "in", "taut", small_taut)
    outcome = build_report([path], tmp_path / "out", progress=False, sections=("flow",))
    assert outcome.exit_code == 4  # a section that raises is a bug (exit 4), never a failed check
    assert all(e["passed"] for e in outcome.checks if e["kind"] == "verification")
    md = outcome.md_path.read_text(encoding="utf-8")
    assert "**FAIL**: 1 report section(s) raised: an internal error (a bug)" in md
    assert "exit code 4 (internal error (a bug))" in md
    assert "deliberate failure of a test section" in md
    assert "section `flow` raised ZeroDivisionError" in md
    assert "## Verification against exact solutions" in md  # skipped, still shown
    assert "Skipped in this run" in md


def test_unknown_section_name_is_refused_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="unknown report sections"):
        build_report([], tmp_path / "out", sections=("verificaton",))
    assert not (tmp_path / "out").exists()


def test_rebuild_replaces_own_figures_but_never_a_users(tmp_path, small_taut):
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    users = out / "figures" / "users-own.png"
    users.write_bytes(b"not ours")
    path = _write(tmp_path / "in", "taut", small_taut)
    build_report([path], out, progress=False, sections=())
    assert users.read_bytes() == b"not ours"  # not a report folder before: kept
    stale = out / "figures" / "stale-from-last-run.png"
    stale.write_bytes(b"old")
    build_report([path], out, progress=False, sections=())
    assert not stale.exists() and not users.exists()
    assert any((out / "figures").glob("small-taut--*.png"))


def _numbers(results_json: Path) -> str:
    """A case's results.json without the wall times and the provenance, as text."""
    data = json.loads(results_json.read_text(encoding="utf-8"))
    data.pop("timing")
    data.pop("provenance")
    for methods in data.get("modal", {}).values():  # the modal solve's phase times
        for method in methods.values():
            method.pop("timing", None)
    return json.dumps(data, sort_keys=True)


def test_worker_processes_do_not_change_the_report(tmp_path, small_taut, orbit_at_rate):
    # every result, the perturbation analysis's too, comes back from a worker process
    with_perturbation = ROTATING.replace(
        'analyses = ["modal"]', 'analyses = ["modal", "perturbation"]'
    )
    paths = [
        _write(tmp_path / "in", "taut", small_taut),
        _write(tmp_path / "in", "rotating", with_perturbation),
        _write(tmp_path / "in", "orbit", orbit_at_rate("orbit", 1.2e-3)),
    ]
    serial = build_report(paths, tmp_path / "serial", progress=False, sections=(), jobs=1)
    parallel = build_report(paths, tmp_path / "parallel", progress=False, sections=(), jobs=2)
    assert serial.exit_code == parallel.exit_code == 0
    assert parallel.checks == serial.checks
    assert any(e["name"].startswith("perturbation.") for e in parallel.checks)
    # bitwise: every number of every results.json (repr round-trips a float exactly)
    for name in ("small-taut", "small-rotating", "orbit"):
        one, two = (
            _numbers(tmp_path / run / "cases" / name / "results.json")
            for run in ("serial", "parallel")
        )
        assert one == two, name
    with pytest.raises(ValueError, match="jobs"):
        build_report(paths, tmp_path / "never", jobs=0)


# --------------------------------------------------------------------------- the summary:
# kinds counted apart, overrides and not-verified numbers listed
def _registered(monkeypatch, name: str, run) -> None:
    """Put ``run`` in place of the 'modal' analysis (our own registry; in-process only)."""
    import dataclasses

    from fem_tether.analyses import REGISTRY

    monkeypatch.setitem(REGISTRY, "modal", dataclasses.replace(REGISTRY["modal"], run=run))


def test_summary_counts_kinds_lists_overrides_and_not_verified(tmp_path, monkeypatch, small_taut):
    from fem_tether.analyses import modal
    from fem_tether.analysis import AnalysisOutput
    from fem_tether.checks import NotVerified, make_check

    def run(case, previous):  # the real modal analysis, plus two entries of other kinds
        out = modal.run(case, previous)
        extra = (
            make_check("modal.test.invariant", "consistency", 1.1, 1.0, 1e-3, error_model="test"),
            NotVerified("modal.test.unverified", "no independent reference (test)"),
        )
        return AnalysisOutput("modal", out.results, out.checks + extra, out.timing, out.data)

    _registered(monkeypatch, "fem_tether_report_test_modal", run)
    name = "modal.in_plane.fem.omega_1.vs_exact"
    loose = (
        small_taut + f'\n[tolerances]\n"{name}" = 5e-7\n"modal.in_plane.fem.omega_2.vs_exact"'
        " = 1.0\n"
    )
    reasoned = (
        ROTATING.replace(
            'analyses = ["modal"]',
            'analyses = ["modal"]\ntolerances_reason = "hardware scatter (test)"',
        )
        + '\n[tolerances]\n"modal.equilibrium.root_tension.vs_integrated" = 1e-3\n'
    )
    paths = [_write(tmp_path / "in", "taut", loose), _write(tmp_path / "in", "rot", reasoned)]
    outcome = build_report(paths, tmp_path / "out", progress=False, sections=(), jobs=1)
    assert outcome.exit_code == 0  # a consistency failure does not decide
    summary = json.loads(outcome.summary_path.read_text(encoding="utf-8"))
    assert sorted((n["case"], n["name"]) for n in summary["not_verified"]) == [
        ("small-rotating", "modal.test.unverified"),
        ("small-taut", "modal.test.unverified"),
    ]
    assert all(n["reason"] == "no independent reference (test)" for n in summary["not_verified"])
    md = outcome.md_path.read_text(encoding="utf-8")
    n_ver = sum(e["kind"] == "verification" for e in outcome.checks)
    assert (
        f"{n_ver} of {n_ver} verification checks passed; 0 of 2 consistency checks agree "
        "(2 disagree: shown, not deciding)" in md
    )
    assert "2 number(s) not verified; 3 tolerance override(s)" in md
    assert (
        "*Consistency checks that disagree (shown and counted, not deciding the exit code)*" in md
    )
    assert "inconsistent (shown, not deciding)" in md
    # the overrides: case, check, default, applied, reason
    assert (
        f"| small-taut | `{name}` | verification | 1e-07 | 5e-07 | none given (within 10x "
        "the default) | PASS |" in md
    )
    assert (
        "| small-taut | `modal.in_plane.fem.omega_2.vs_exact` | verification | 1e-07 | 1e-06 "
        "| none given: capped at 10x the default (case.tolerances_reason lifts the cap) |" in md
    )
    assert (
        "| small-rotating | `modal.equilibrium.root_tension.vs_integrated` | verification | "
        "1e-07 | 0.001 | hardware scatter (test) | PASS |" in md
    )
    assert "| small-rotating | `modal.test.unverified` | no independent reference (test) |" in md
    # per case: verification, consistency, comparison, not verified
    for case in ("small-taut", "small-rotating"):
        v = [e for e in outcome.checks if e["case"] == case and e["kind"] == "verification"]
        assert f"| `{case}` | PASS | {len(v)}/{len(v)} | 0/1 | 0/0 | 1 |" in md, case


def test_a_crashing_case_is_exit_4_and_the_summary_says_so(tmp_path, monkeypatch, small_taut):
    def run(case, previous):
        raise ZeroDivisionError("deliberate bug in a test analysis")

    _registered(monkeypatch, "fem_tether_report_test_raising", run)
    path = _write(tmp_path / "in", "taut", small_taut)
    outcome = build_report([path], tmp_path / "out", progress=False, sections=(), jobs=1)
    assert outcome.exit_code == 4
    md = outcome.md_path.read_text(encoding="utf-8")
    assert "**FAIL**: 1 case(s) ended in an internal error (a bug)" in md
    assert "| `small-taut` | FAIL: internal error (exit 4) |" in md
    assert "ZeroDivisionError: deliberate bug in a test analysis" in md

"""Unit tests of the report pieces that need no solve: renderers, formats, fits, errata."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.checks import make_check
from fem_tether.report.blocks import Figure, Paragraph, Section, Table
from fem_tether.report.build import ReportOutcome, worst_exit_code
from fem_tether.report.render_html import inline, render_html
from fem_tether.report.render_md import render_markdown
from fem_tether.report.sections.errata import build as build_errata
from fem_tether.report.sections.errata import load_errata
from fem_tether.report.sections.summary import CaseLine, build_summary
from fem_tether.studies.verification import observed_order

PNG_1X1 = bytes.fromhex(
    "89504e470d0a1a0a0000000d4948445200000001000000010806000000"
    "1f15c4890000000d49444154789c6360f8cfc0f01f0005000201e2d5"
    "a8c40000000049454e44ae426082"
)


def test_worst_exit_code_ranks_bad_input_over_no_solution_over_failure():
    assert worst_exit_code([0, 1, 3, 2]) == 2
    assert worst_exit_code([1, 3, 0]) == 3
    assert worst_exit_code([0, 1, 0]) == 1
    assert worst_exit_code([]) == 0


def test_inline_markup_escapes_html_and_keeps_code_literal():
    out = inline("a <script>x</script> `b*c*<d>` **bold** *em* ω_n^*")
    assert "<script>" not in out
    assert "&lt;script&gt;" in out
    assert "<code>b*c*&lt;d&gt;</code>" in out
    assert "<strong>bold</strong>" in out
    assert "<em>em</em>" in out
    assert "ω_n^*" in out  # a lone star is not emphasis


class _Balance(HTMLParser):
    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self):
        super().__init__()
        self.stack, self.errors = [], []

    def handle_starttag(self, tag, attrs):
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
        else:
            self.stack.pop()


def test_html_renderer_nests_sections_and_embeds_figures(tmp_path: Path):
    png = tmp_path / "f.png"
    png.write_bytes(PNG_1X1)
    inner = Section(
        "Inner | part",
        (Table(("a", "b|c"), (("1", "PASS"), ("2", "FAIL"))), Figure(png, "caption with <tag>")),
    )
    doc = render_html("Title", [Section("Outer", (Paragraph("text"), inner)), Section("Outer", ())])
    parser = _Balance()
    parser.feed(doc)
    assert parser.errors == [] and parser.stack == []
    assert 'src="data:image/png;base64,' in doc
    assert '<td class="fail">FAIL</td>' in doc and '<td class="pass">PASS</td>' in doc
    assert 'id="outer"' in doc and 'id="outer-2"' in doc  # unique anchors
    assert "caption with &lt;tag&gt;" in doc


def test_markdown_renderer_escapes_pipes_and_links_figures_relatively(tmp_path: Path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    png = outside / "g.png"
    png.write_bytes(PNG_1X1)
    report = tmp_path / "report"
    report.mkdir()
    md = render_markdown(
        "T", [Section("S", (Table(("x",), (("a|b",),)), Figure(png, "cap")))], report
    )
    assert r"| a\|b |" in md
    assert "](figures/g.png)" in md
    assert (report / "figures" / "g.png").read_bytes() == PNG_1X1
    assert "## S" in md and "1. [S](#s)" in md


def test_observed_order_recovers_the_exponent_of_a_power_law():
    dofs = np.array([10.0, 20.0, 40.0, 80.0])
    errors = 3.0 * dofs**-4.0
    assert_allclose(observed_order(dofs, errors), 4.0, rtol=1e-12)
    # points at the round-off floor are left out of the fit
    errors_floor = np.array([3e-4, 2e-5, 1e-13, 1e-13])
    assert_allclose(
        observed_order(dofs, errors_floor, floor=1e-11),
        np.log(3e-4 / 2e-5) / np.log(2.0),
        rtol=1e-12,
    )
    assert np.isnan(observed_order(dofs[:1], errors[:1]))


def test_errata_are_merged_from_single_and_array_files(tmp_path: Path):
    (tmp_path / "eq15.toml").write_text(
        'equation = "(15)"\nprinted = "b_n = a"\ncorrected = "b_n = b"\nevidence = "FEM"\n',
        encoding="utf-8",
    )
    (tmp_path / "flow.toml").write_text(
        '[[erratum]]\nequation = "(27)"\nprinted = "p"\ncorrected = "c"\nevidence = "e"\n'
        'test = "tests/test_x.py::test_y"\n'
        '[[erratum]]\nequation = "(30)"\nprinted = "p2"\ncorrected = "c2"\nevidence = "e2"\n',
        encoding="utf-8",
    )
    (tmp_path / "bad.toml").write_text("equation = [", encoding="utf-8")
    errata, problems = load_errata(tmp_path)
    assert [e["equation"] for e in errata] == ["(15)", "(27)", "(30)"]
    assert len(problems) == 1 and "bad.toml" in problems[0]
    section = build_errata(tmp_path)
    table = next(b for b in section.blocks if isinstance(b, Table))
    assert table.header[:4] == ("equation", "printed", "corrected", "evidence")
    assert any("tests/test_x.py::test_y" in cell for row in table.rows for cell in row)


def test_summary_shows_comparison_checks_without_failing_them():
    ver = make_check("modal.a", "verification", 1.0 + 1e-3, 1.0, 1e-6)
    cmp_ = make_check("perturbation.b", "comparison", 1.2, 1.0, 0.05)
    checks = [dict(ver.to_dict(), case="c1"), dict(cmp_.to_dict(), case="c1")]
    section = build_summary(checks, [CaseLine("c1", 1, None, 0.5)], [], 1, 1.0)
    text = json.dumps([getattr(b, "text", "") for b in section.blocks])
    assert "FAIL" in text and "0 of 1 verification" in text
    all_checks = next(b for b in section.blocks if isinstance(b, Section)).blocks[0]
    results = {row[1]: row[-1] for row in all_checks.rows}
    assert results["`modal.a`"] == "FAIL"
    assert results["`perturbation.b`"].startswith("outside expected")
    assert "FAIL" not in results["`perturbation.b`"]


def test_report_outcome_is_frozen(tmp_path: Path):
    out = ReportOutcome(0, tmp_path / "s", tmp_path / "h", tmp_path / "m", ())
    with pytest.raises(AttributeError):
        out.exit_code = 1  # type: ignore[misc]


def test_summary_shows_a_nan_check_value_and_ranks_it_worst():
    nan = make_check("modal.nan", "verification", float("nan"), 1.0, 1e-6).to_dict()
    ok = make_check("modal.ok", "verification", 1.0 + 1e-7, 1.0, 1e-6).to_dict()
    assert nan["value"] is None and nan["rel_error"] is None
    checks = [dict(nan, case="c1"), dict(ok, case="c1")]
    section = build_summary(checks, [CaseLine("c1", 1, None, 0.5)], [], 1, 1.0)
    md = render_markdown("T", [section], Path("."))
    assert "| c1 | `modal.nan` | verification | NaN | 1 | NaN |" in md
    assert "Worst verification error, relative to its tolerance: `modal.nan`" in md


def test_summary_counts_consistency_apart_and_never_as_a_failure():
    checks = [
        dict(
            make_check(
                "transient.rk4_vs_dop853", "consistency", 1.1, 1.0, 1e-3, error_model="m"
            ).to_dict(),
            case="c1",
        ),
        dict(make_check("modal.a", "verification", 1.0, 1.0, 1e-6).to_dict(), case="c1"),
    ]
    section = build_summary(checks, [CaseLine("c1", 0, None, 0.5)], [], 0, 1.0)
    md = render_markdown("T", [section], Path("."))
    assert (
        "**PASS**: 1 of 1 verification checks passed; 0 of 1 consistency checks agree "
        "(1 disagree: shown, not deciding)" in md
    )
    assert "| c1 | `transient.rk4_vs_dop853` | consistency |" in md
    assert "inconsistent (shown, not deciding) |" in md and "| FAIL |" not in md
    html = render_html("T", [section])
    assert '<td class="warn">inconsistent (shown, not deciding)</td>' in html


def test_every_erratum_names_tests_that_run_and_pass():
    """Each recorded erratum is complete and its evidence is a test that is collected,
    not skipped, and passes (not merely a ``def`` of that name somewhere in a file)."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    errata, problems = load_errata()
    assert errata and not problems, problems
    assert {e["file"] for e in errata} >= {"perturbation.toml", "galerkin.toml"}
    ids = set()
    for e in errata:
        for key in ("equation", "printed", "corrected", "evidence", "test"):
            assert str(e.get(key, "")).strip(), f"{e['file']} {e['equation']}: empty {key}"
        named = [t.strip() for t in e["test"].split(";") if t.strip()]
        assert named and all("::" in t and (root / t.split("::")[0]).is_file() for t in named), (
            f"{e['file']} {e['equation']}: {e['test']}"
        )
        ids.update(named)
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-rA", "-p", "no:cacheprovider", *sorted(ids)],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-3000:]
    passed = {
        line.split()[1].split("[")[0]
        for line in done.stdout.splitlines()
        if line.startswith("PASSED ")
    }
    assert passed == ids, f"not run or not passed: {sorted(ids - passed)}"
    assert " skipped" not in done.stdout and "xfail" not in done.stdout

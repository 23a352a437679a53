"""render.paper: the paper's Figures 4–7."""

from __future__ import annotations

import pytest

from conftest import SCENARIOS
from render.support import assert_figure, layout_problems
from shapemotion.render import paper


@pytest.fixture(scope="module")
def figures():
    return paper.build_figures(SCENARIOS)


def test_paper_figures_all_present():
    figs = paper.paper_figures(SCENARIOS)
    assert sorted(figs) == sorted(paper.PAPER_FIGURES)
    assert len(figs) == 10
    for data in figs.values():
        assert_figure(data, paper.PAPER_SIZE)


def test_paper_figures_laid_out_without_overlap(figures):
    for key, fig in figures.items():
        assert layout_problems(fig) == [], key


def test_captions_never_break_inside_parentheses(figures):
    """Fig. 6(b)'s caption used to break inside "(w = (1,⏎1))"."""
    for key, fig in figures.items():
        # _supxlabel: matplotlib keeps the caption there (no public getter).
        for line in fig._supxlabel.get_text().split("\n"):
            assert line.count("(") == line.count(")"), (key, line)
    assert "(w\u00a0=\u00a0(1,\u00a01))" in figures["fig6b.png"]._supxlabel.get_text()


def test_installed_paper_scenarios_match_the_shipped_ones():
    # `shapemotion figures` works outside a checkout from copies installed with the package;
    # they must not drift from scenarios/.
    from importlib.resources import files

    for name in ("paper-two-poses.toml", "paper-three-poses.toml"):
        installed = (files("shapemotion") / "paper" / name).read_text()
        assert installed == (SCENARIOS / name).read_text(), name

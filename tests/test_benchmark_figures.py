"""What the benchmark figures draw: a row's colour and marker are its name's, and the legend says so."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

matplotlib = pytest.importorskip("matplotlib")

from benchmarks.compile_ports.report import figure  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"


def _style(line) -> tuple:
    return (matplotlib.colors.to_hex(line.get_color()), line.get_marker(), line.get_linestyle())


@pytest.mark.parametrize("stem", sorted(p.stem for p in RESULTS.glob("compile_peers*.json")))
def test_every_line_has_its_names_style_and_the_legend_matches_it(stem):
    """compile_peers.png shared one legend between panels that coloured rows by their own order: a line
    labelled lambdify was SymEngine's, an olive line had no entry, two rows shared one marker."""
    payload = json.loads((RESULTS / f"{stem}.json").read_text())
    fig = figure(payload)
    [legend] = fig.legends
    legend_style = {text.get_text(): _style(handle) for text, handle in zip(legend.get_texts(), legend.legend_handles)}
    drawn: dict[str, set] = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            drawn.setdefault(line.get_label(), set()).add(_style(line))
    assert set(drawn) == set(legend_style)  # every plotted row has an entry, every entry a row
    for name, styles in drawn.items():
        assert styles == {legend_style[name]}, name  # one style per name, in every panel
    pairs = [style[:2] for style in legend_style.values()]
    assert len(set(pairs)) == len(pairs)  # no two names share colour and marker
    # the legend covers no panel (it covered line ends in compile_peers_pendulum20.png)
    fig.canvas.draw()
    box = legend.get_window_extent()
    for ax in fig.axes:
        if ax.get_visible() and ax.axison:
            assert not box.overlaps(ax.get_window_extent()), ax.get_title()
    matplotlib.pyplot.close(fig)

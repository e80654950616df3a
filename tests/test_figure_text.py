"""Every figure a new user gets shows its text whole: titles inside the canvas, marks not on top of each other,
and a legend or colour-bar label that names only what is drawn (issue 23, section 4)."""

from __future__ import annotations

import contextlib
import dataclasses

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.contour import ContourSet
from matplotlib.figure import Figure

from nailkit.cables import load_cable
from nailkit.geometry.design import default_design
from nailkit.model.study import SweepConfig, run_sweep

SLACK_PX = 1.0


@contextlib.contextmanager
def capturing():
    """Collect every Figure saved inside the block (the figure object itself, laid out as it was saved)."""
    figures: list[Figure] = []
    original = Figure.savefig

    def capture(self, *args, **kwargs):
        original(self, *args, **kwargs)
        if self not in figures:
            figures.append(self)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Figure, "savefig", capture)
        yield figures


@pytest.fixture
def saved_figures():
    with capturing() as figures:
        yield figures


def draw(fig: Figure):
    """Draw ``fig`` on an Agg canvas as it was laid out when saved; returns the renderer."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _texts(fig: Figure):
    """(artist, window extent) of every visible, non-empty title, axis label, annotation and legend text of ``fig``."""
    renderer = draw(fig)
    artists = [fig._suptitle] if fig._suptitle is not None else []
    for ax in fig.axes:
        artists += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        legend = ax.get_legend()
        artists += list(legend.get_texts()) + [legend.get_title()] if legend is not None else []
    for artist in artists:
        if artist.get_visible() and artist.get_text().strip():
            yield artist, artist.get_window_extent(renderer)


def assert_text_inside(fig: Figure) -> None:
    """No text of ``fig`` reaches past the canvas."""
    box = fig.bbox
    for artist, extent in _texts(fig):
        assert (extent.x0 >= box.x0 - SLACK_PX and extent.x1 <= box.x1 + SLACK_PX
                and extent.y0 >= box.y0 - SLACK_PX and extent.y1 <= box.y1 + SLACK_PX), \
            f"text {artist.get_text()!r} at {extent.bounds} is clipped by the {box.bounds} canvas"


def annotations(fig: Figure) -> list:
    return [a for ax in fig.axes for a in ax.texts]


def sweep(out, **overrides):
    """(the sweep's result, its figures by file stem) of a small sweep of the shipped default design."""
    values = dict(design=default_design(), cables=(load_cable("usb-6mm"), load_cable("nylon-rope-24mm")),
                  inner_radii_mm=tuple(np.arange(8.0, 40.0, 2.0)), cable_diameters_mm=(4.0, 6.0, 12.0, 24.0, 30.0),
                  stroke_step_mm=10.0, mus=(0.3, 0.7), tip_thicknesses_mm=(1.2,), outer_radius_span_mm=(2.0, 6.0))
    values.update(overrides)
    with capturing() as saved:
        result = run_sweep(SweepConfig(**values), out)
    return result, {p.stem: f for p, f in zip([p for p in result.paths if p.suffix == ".png"], saved)}


@pytest.fixture(scope="module")
def default_sweep(tmp_path_factory):
    return sweep(tmp_path_factory.mktemp("sweep") / "out")


def test_the_sweep_figures_keep_their_titles_inside(default_sweep):
    _, figures = default_sweep
    assert set(figures) == {"fig1_force_curves", "fig2_slack_window", "fig3_best_ratio", "fig4_crossover",
                            "fig5_strength"}
    for fig in figures.values():
        assert_text_inside(fig)


def test_one_label_where_the_design_is_the_recommended_nail(default_sweep):
    result, figures = default_sweep
    assert result.recommendation.best.inner_radius_mm == default_design().inner_radius_mm  # the shipped default
    for stem in ("fig2_slack_window", "fig3_best_ratio", "fig4_crossover"):
        fig = figures[stem]
        marks = [a for a in annotations(fig) if "14.5" in a.get_text()]
        assert marks and len(marks) == len(fig.axes) // 2, [a.get_text() for a in marks]  # one per map panel
        assert all("design" in a.get_text() and "recommended" in a.get_text() for a in marks)


def test_marks_at_different_radii_do_not_overlap(tmp_path):
    design = dataclasses.replace(default_design(), inner_radius_mm=15.0, outer_radius_mm=21.5)
    result, figures = sweep(tmp_path / "out", design=design, mus=(0.7,))
    assert result.recommendation.best.inner_radius_mm == 14.5  # 0.5 mm from the design: the labels would touch
    fig = figures["fig2_slack_window"]
    renderer = draw(fig)
    boxes = [a.get_window_extent(renderer) for a in annotations(fig)]
    assert len(boxes) == 2
    assert not boxes[0].overlaps(boxes[1]), [b.bounds for b in boxes]


def test_the_ratio_map_names_the_contour_only_where_it_is_drawn(default_sweep):
    _, figures = default_sweep
    fig = figures["fig3_best_ratio"]
    drawn = any(isinstance(c, ContourSet) for ax in fig.axes for c in ax.collections)
    labels = [ax.get_ylabel() for ax in fig.axes] + [ax.get_title() for ax in fig.axes]
    named = any("cyan" in text for text in labels)
    assert named == drawn, labels


def test_the_top_view_wraps_a_long_title(tmp_path, saved_figures):
    from nailkit.routing_world.top_view import write_top_view
    from nailkit.routing_world.world import SlotTruth

    slot = SlotTruth("u-clip-8", (0.0, 0.0, 0.01), (1.0, 0.0, 0.0), 0.05, 0.03, 0.01, 0.02)
    centreline = np.column_stack([np.linspace(-0.2, 0.2, 30), np.zeros(30), np.full(30, 0.003)])
    title = "usb-6mm, seed 1, pick-and-place\nother: grasp lost during place_1: no jaw touched the cable for 0.3 s " \
            "while the plan held it (since t = 9.36 s)"
    write_top_view(tmp_path / "top.png", [slot], centreline, centreline[0], title=title)
    assert_text_inside(saved_figures[-1])


def test_the_plan_plots_wrap_a_long_title(tmp_path, saved_figures):
    from test_planning_tasks import line_task

    from nailkit.planning.pick_and_place import plan_pick_and_place
    from nailkit.planning.single_grasp import plan_single_grasp
    from nailkit.planning.plot import write_plan_plot

    task = line_task()
    design = dataclasses.replace(default_design(), name="a-long-design-name-" * 3)
    for made in (plan_single_grasp(task, design, load_cable("usb-6mm")),
                 plan_pick_and_place(task, design, load_cable("usb-6mm"), 1)):
        write_plan_plot(tmp_path / "plan.png", made, task)
        assert_text_inside(saved_figures[-1])

"""Tests of rotlib.plot: the helpers draw what the geometry says, with an opaque white background."""
import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rotlib import plot  # noqa: E402


def rot_z_by_hand(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def quiver_shaft(artist):
    """(tail, tip) of a one-arrow 3D quiver: matplotlib stores the shaft as the segment [tip, tail]."""
    tip, tail = np.asarray(artist._segments3d[0])
    return tail, tip


def test_book_style_gives_opaque_white_figures():
    with plot.book_style():
        fig = plt.figure()
        assert matplotlib.colors.to_rgba(fig.get_facecolor()) == (1.0, 1.0, 1.0, 1.0)
        assert matplotlib.rcParams["savefig.transparent"] is False
    # outside the block the previous style is back
    assert matplotlib.rcParams["figure.facecolor"] == matplotlib.rcParamsDefault["figure.facecolor"]


def test_new_figure_is_white_even_with_a_transparent_style():
    with matplotlib.rc_context({"figure.facecolor": (1, 1, 1, 0)}):
        fig, axes = plot.new_figure(ncols=2)
    assert len(axes) == 2 and all(plot.is_3d(ax) for ax in axes)
    assert matplotlib.colors.to_rgba(fig.get_facecolor())[3] == 1.0
    assert matplotlib.colors.to_rgba(plot.finish(fig).get_facecolor()) == (1.0, 1.0, 1.0, 1.0)


def test_draw_frame_draws_the_columns_of_the_matrix():
    fig, (ax,) = plot.new_figure()
    R = rot_z_by_hand(np.pi / 6)
    arrows = plot.draw_frame(ax, R, origin=(0.5, 0.0, 0.0), label="B", scale=2.0)
    assert len(arrows) == 3
    for k, arrow in enumerate(arrows):
        tail, tip = quiver_shaft(arrow)
        np.testing.assert_allclose(tail, [0.5, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(tip - tail, 2.0 * R[:, k], atol=1e-12)
    labels = {text.get_text() for text in ax.texts}
    assert {"$x_{B}$", "$y_{B}$", "$z_{B}$"} <= labels


def test_draw_vector_in_2d_points_from_origin_to_tip():
    fig, (ax,) = plot.new_figure(projection=None, limit=5)
    arrow = plot.draw_vector(ax, [4.0, 1.0], origin=[0.5, 0.5], label="$z$")
    np.testing.assert_allclose(arrow.xy, [4.5, 1.5])
    np.testing.assert_allclose(arrow.xyann, [0.5, 0.5])


def test_circle_points_follow_the_right_hand_rule():
    points = plot.circle_points([0, 0, 2], radius=2.0, start=[1, 0, 5], angle=np.pi / 2, num=3)
    np.testing.assert_allclose(points, [[2, 0, 0], [np.sqrt(2), np.sqrt(2), 0], [0, 2, 0]], atol=1e-12)
    ring = plot.circle_points([1, 1, 1], radius=0.7, center=[1, 2, 3])
    np.testing.assert_allclose(np.linalg.norm(ring - [1, 2, 3], axis=1), 0.7)
    np.testing.assert_allclose((ring - [1, 2, 3]) @ np.ones(3), 0.0, atol=1e-12)


def test_draw_arc_ends_at_the_turned_start_direction():
    fig, (ax,) = plot.new_figure()
    line = plot.draw_arc(ax, [1, 0, 0], [0, 1, 0], np.pi / 6, radius=1.0, label="30")
    xs, ys, zs = line.get_data_3d()
    np.testing.assert_allclose([xs[-1], ys[-1], zs[-1]], [0, np.cos(np.pi / 6), np.sin(np.pi / 6)], atol=1e-12)


@pytest.mark.parametrize(
    "call, error",
    [
        (lambda ax: plot.draw_frame(ax, np.eye(2)), ValueError),
        (lambda ax: plot.draw_frame(ax, "not a matrix"), TypeError),
        (lambda ax: plot.draw_vector(ax, [1, 2]), ValueError),
        (lambda ax: plot.draw_vector(ax, [1, np.nan, 0]), ValueError),
        (lambda ax: plot.draw_vector(ax, np.ones((2, 3))), ValueError),
        (lambda ax: plot.draw_vector(ax, None), TypeError),
        (lambda ax: plot.draw_circle(ax, [0, 0, 0]), ValueError),
        (lambda ax: plot.draw_arc(ax, [0, 0, 1], [0, 0, 3], 1.0), ValueError),
    ],
)
def test_bad_input_names_what_was_expected(call, error):
    fig, (ax,) = plot.new_figure()
    with pytest.raises(error, match="must"):
        call(ax)


def test_frame_needs_a_3d_axes():
    fig, (ax,) = plot.new_figure(projection=None)
    with pytest.raises(TypeError, match="3D"):
        plot.draw_frame(ax, np.eye(3))


def test_smallest_text_px_converts_points_to_pixels():
    fig = plt.figure(figsize=(2, 2), dpi=100)
    assert plot.smallest_text_px(fig) is None  # no text at all
    fig.text(0.1, 0.5, "big", fontsize=20)
    fig.text(0.1, 0.2, "small", fontsize=9)
    fig.text(0.1, 0.8, "   ", fontsize=2)  # blank text is not text a reader has to read
    hidden = fig.text(0.5, 0.5, "hidden", fontsize=3)
    hidden.set_visible(False)
    assert plot.smallest_text_px(fig) == pytest.approx(9 * 100 / 72)
    assert plot.smallest_text_px(fig, dpi=200) == pytest.approx(9 * 200 / 72)


def test_figure_png_records_the_smallest_text_size():
    PIL = pytest.importorskip("PIL.Image")
    import io

    with plot.book_style():
        fig, (ax,) = plot.new_figure(projection=None)
        ax.legend(handles=ax.plot([0, 1], [0, 1], label="a line"), fontsize=7)
        png = plot.figure_png(fig)
    image = PIL.open(io.BytesIO(png))
    assert float(image.text[plot.SMALLEST_TEXT_KEY]) == pytest.approx(7 * 100 / 72, abs=1e-3)


def test_book_figures_use_no_text_below_the_book_size():
    """With the book's style, the helpers' texts (labels, titles, arrow labels) are all at least 12 pt."""
    with plot.book_style():
        fig, (ax3d,) = plot.new_figure(title="a frame")
        plot.draw_frame(ax3d, rot_z_by_hand(0.3), label="B")
        plot.draw_arc(ax3d, [0, 0, 1], [1, 0, 0], 0.3, label="0.3")
        assert plot.smallest_text_px(fig) == pytest.approx(12 * 100 / 72)
        # the 3D grid keeps its lines but shows no numbers
        assert all(not label.get_text() for label in ax3d.xaxis.get_ticklabels())
        fig2d, (ax2d,) = plot.new_figure(projection=None, limit=2)
        assert plot.smallest_text_px(fig2d) == pytest.approx(12 * 100 / 72)


def test_many_panels_reflow_into_rows_of_two_that_fit_a_phone():
    assert plot.grid_shape(1) == (1, 1) and plot.grid_shape(2) == (1, 2)
    assert plot.grid_shape(3) == (2, 2) and plot.grid_shape(4) == (2, 2) and plot.grid_shape(5, 3) == (2, 3)
    fig, axes = plot.new_figure(ncols=4, width=3.0)
    assert len(axes) == 4
    rows = [ax.get_subplotspec().rowspan.start for ax in axes]
    columns = [ax.get_subplotspec().colspan.start for ax in axes]
    assert (rows, columns) == ([0, 0, 1, 1], [0, 1, 0, 1])  # reading order
    width, height = fig.get_size_inches()
    assert width <= plot.PHONE_ROW_WIDTH + 1e-12 and height == pytest.approx(2 * width / 2)
    single, _ = plot.new_figure(width=5.0)
    assert single.get_size_inches()[0] == pytest.approx(5.0)  # one panel keeps the width asked for
    with pytest.raises(ValueError, match="max_columns"):
        plot.new_figure(ncols=2, max_columns=0)

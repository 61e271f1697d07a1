"""Matplotlib helpers shared by the book's figures (optional extra: ``pip install rotlib[plot]``).

Every figure of the book is drawn with these helpers so that all chapters look alike and stay readable in
light and dark mode: an opaque white background, black text, and the colour-blind-safe Okabe-Ito colours.
The helpers only draw; the rotations themselves come from rotlib (e.g. ``draw_frame(ax, rot_z(0.5))``).

Conventions: a frame's orientation is a rotation matrix ``A_R_B`` whose *columns* are the axes of {B}
written in {A} (Book: chapters/rotation_matrices.md, eq-direction-cosines). Angles are in radians.

Example
-------
Input::

    from rotlib import rot_z
    from rotlib.plot import book_style, new_figure, draw_frame
    with book_style():
        fig, (ax,) = new_figure()
        draw_frame(ax, np.eye(3), label="A", linestyle="--")
        draw_frame(ax, rot_z(np.pi / 6), label="B")

Output: a figure with the world frame {A} dashed and {B} turned by 30 degrees about z.
"""
from __future__ import annotations

from collections.abc import Sequence
from contextlib import AbstractContextManager
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate

try:
    import matplotlib
    import matplotlib.pyplot as plt
    from cycler import cycler
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d import Axes3D
except ImportError as error:  # pragma: no cover - depends on the installation
    raise ImportError("rotlib.plot needs matplotlib: pip install 'rotlib[plot]'") from error

# Okabe-Ito colours: distinguishable with colour-blindness and on white paper.
VERMILLION = "#D55E00"
BLUISH_GREEN = "#009E73"
BLUE = "#0072B2"
ORANGE = "#E69F00"
SKY_BLUE = "#56B4E9"
REDDISH_PURPLE = "#CC79A7"
YELLOW = "#F0E442"
BLACK = "#000000"
GREY = "#7F7F7F"
# x, y, z axes of a frame (the usual red, green, blue order, in colour-blind-safe shades).
FRAME_COLORS = (VERMILLION, BLUISH_GREEN, BLUE)
PALETTE = (BLUE, VERMILLION, BLUISH_GREEN, REDDISH_PURPLE, ORANGE, SKY_BLUE, BLACK)

BOOK_RC: dict[str, Any] = {
    "figure.facecolor": "white",
    "figure.edgecolor": "white",
    "axes.facecolor": "white",
    "savefig.facecolor": "white",
    "savefig.edgecolor": "white",
    "savefig.transparent": False,
    "text.color": BLACK,
    "axes.labelcolor": BLACK,
    "axes.edgecolor": "#333333",
    "xtick.color": "#333333",
    "ytick.color": "#333333",
    "axes.prop_cycle": cycler(color=list(PALETTE)),
    "font.size": 11,
    "axes.titlesize": 12,
    "legend.fontsize": 10,
    "legend.framealpha": 1.0,
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "lines.linewidth": 2.0,
}


def book_style() -> AbstractContextManager[None]:
    """Context manager applying the book's matplotlib style (opaque white background, Okabe-Ito colours).

    Example Input: ``with book_style(): fig, axes = new_figure()``
    Output: figures created inside the block have a white, opaque background.
    """
    return matplotlib.rc_context(BOOK_RC)  # type: ignore[arg-type]  # rc keys are checked at runtime


def use_book_style() -> None:
    """Apply the book's style for the rest of the session (a chapter calls it once, at the top).

    Example Input: ``use_book_style()``; Output: ``matplotlib.rcParams["figure.facecolor"] == "white"``.
    """
    matplotlib.rcParams.update(BOOK_RC)  # type: ignore[arg-type]


def _as_vector(value: ArrayLike, size: int, name: str) -> NDArray[np.float64]:
    """A finite float vector of shape (size,), or rotlib's TypeError/ValueError naming ``name``."""
    array = _validate.real_array(value, "rotlib.plot", name, (size,), f" ({size} coordinates)")
    if array.shape != (size,):
        raise ValueError(f"rotlib.plot: {name} must be one vector of shape ({size},); got shape {array.shape}")
    return array


def _as_matrix(value: ArrayLike, name: str) -> NDArray[np.float64]:
    array = _validate.real_array(value, "rotlib.plot", name, (3, 3), " (a 3x3 rotation matrix)")
    if array.shape != (3, 3):
        raise ValueError(f"rotlib.plot: {name} must be one matrix of shape (3, 3); got shape {array.shape}")
    return array


def is_3d(ax: Axes) -> bool:
    """True for a 3D (mplot3d) axes, False for an ordinary 2D axes."""
    return getattr(ax, "name", "") == "3d"


def setup_axes3d(ax: Axes3D, limit: float = 1.2, elev: float = 22.0, azim: float = 35.0, title: str | None = None,
                 labels: Sequence[str] = ("x", "y", "z")) -> Axes3D:
    """Prepare a 3D axes: equal scale on all axes from ``-limit`` to ``limit``, light panes, axis labels.

    ``elev`` and ``azim`` are matplotlib's view angles in degrees (the only degrees of this module).
    Example Input: ``setup_axes3d(ax, limit=1.5, title="{B} in {A}")``; Output: the same ``ax``.
    """
    if not is_3d(ax):
        raise TypeError("setup_axes3d needs a 3D axes (projection='3d'), got a 2D axes")
    ax.set_xlim(-limit, limit)
    ax.set_ylim(-limit, limit)
    ax.set_zlim(-limit, limit)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.set_zlabel(labels[2])
    ticks = np.linspace(-limit, limit, 5)
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_zticks(ticks)
    ax.tick_params(labelsize=8)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_pane_color((0.96, 0.96, 0.96, 1.0))
    if title:
        ax.set_title(title)
    return ax


def setup_axes2d(ax: Axes, limit: float = 1.2, title: str | None = None, labels: Sequence[str] = ("x", "y"),
                 grid: bool = True) -> Axes:
    """Prepare a 2D axes: equal aspect from ``-limit`` to ``limit``, thin lines through the origin.

    Example Input: ``setup_axes2d(ax, limit=5, labels=("Re", "Im"))``; Output: the same ``ax``.
    """
    if is_3d(ax):
        raise TypeError("setup_axes2d needs a 2D axes, got a 3D axes")
    ax.set_xlim(-limit, limit)
    ax.set_ylim(-limit, limit)
    ax.set_aspect("equal")
    ax.axhline(0.0, color=GREY, linewidth=0.8, zorder=0)
    ax.axvline(0.0, color=GREY, linewidth=0.8, zorder=0)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    if grid:
        ax.grid(True, color="#DDDDDD", linewidth=0.6, zorder=0)
    if title:
        ax.set_title(title)
    return ax


def new_figure(ncols: int = 1, nrows: int = 1, projection: str | None = "3d", width: float = 4.2,
               height: float | None = None, limit: float = 1.2, **setup: Any) -> tuple[Figure, list[Any]]:
    """A figure with ``nrows * ncols`` prepared axes (3D by default, ``projection=None`` for 2D).

    Returns ``(fig, axes)`` with ``axes`` a flat list. The figure background is opaque white whatever the
    style in force. Extra keywords go to :func:`setup_axes3d` / :func:`setup_axes2d`.
    Example Input: ``fig, (left, right) = new_figure(ncols=2)``; Output: a figure with two 3D axes.
    """
    if not (isinstance(ncols, int) and isinstance(nrows, int)) or ncols < 1 or nrows < 1:
        raise ValueError(f"ncols and nrows must be positive integers, got ncols={ncols!r}, nrows={nrows!r}")
    height = width if height is None else height
    fig = plt.figure(figsize=(width * ncols, height * nrows), facecolor="white")
    fig.patch.set_alpha(1.0)
    axes: list[Any] = []
    for index in range(nrows * ncols):
        if projection == "3d":
            ax = fig.add_subplot(nrows, ncols, index + 1, projection="3d")
            setup_axes3d(ax, limit=limit, **setup)
        else:
            ax = fig.add_subplot(nrows, ncols, index + 1)
            setup_axes2d(ax, limit=limit, **setup)
        axes.append(ax)
    return fig, axes


def draw_vector(ax: Any, vector: ArrayLike, origin: ArrayLike | None = None, color: str = BLUE, label: str | None = None, linestyle: str = "-",
                linewidth: float = 2.0, alpha: float = 1.0, label_offset: float = 1.08, **kwargs: Any) -> Artist:
    """Draw ``vector`` as an arrow from ``origin`` (the zero vector by default) on a 2D or 3D axes.

    ``label`` is written just beyond the tip (mathtext such as ``"$^AP$"`` works). Returns the artist.
    Example Input: ``draw_vector(ax, [0, 0, 2], label="$P'$")``; Output: an arrow from 0 to (0, 0, 2).
    """
    size = 3 if is_3d(ax) else 2
    tip = _as_vector(vector, size, "vector")
    start = np.zeros(size) if origin is None else _as_vector(origin, size, "origin")
    artist: Artist
    if size == 3:
        artist = ax.quiver(*start, *tip, color=color, linestyle=linestyle, linewidth=linewidth, alpha=alpha,
                           arrow_length_ratio=0.12 if np.linalg.norm(tip) > 0 else 0.0, **kwargs)
    else:
        artist = ax.annotate("", xy=start + tip, xytext=start,
                             arrowprops=dict(arrowstyle="-|>", color=color, linewidth=linewidth,
                                             linestyle=linestyle, alpha=alpha, shrinkA=0, shrinkB=0,
                                             mutation_scale=14), **kwargs)
    if label:
        ax.text(*(start + label_offset * tip), label, color=color, fontsize=11, ha="center", va="center")
    return artist


def draw_frame(ax: Axes3D, R: ArrayLike | None = None, origin: ArrayLike = (0.0, 0.0, 0.0), label: str | None = None, scale: float = 1.0,
               colors: Sequence[str] = FRAME_COLORS, linestyle: str = "-", linewidth: float = 2.0,
               alpha: float = 1.0, axis_names: Sequence[str] = ("x", "y", "z")) -> list[Artist]:
    """Draw a frame: the three columns of ``R`` (``A_R_B``: the axes of {B} in {A}) as arrows from ``origin``.

    The axis tips are labelled ``x_B, y_B, z_B`` when ``label="B"``; ``R=None`` draws the identity.
    Returns the list of the three arrows. Example Input: ``draw_frame(ax, rot_x(np.pi / 6), label="B")``;
    Output: arrows along (1, 0, 0), (0, 0.866, 0.5) and (0, -0.5, 0.866).
    """
    if not is_3d(ax):
        raise TypeError("draw_frame needs a 3D axes (projection='3d')")
    matrix = np.eye(3) if R is None else _as_matrix(R, "R")
    start = _as_vector(origin, 3, "origin")
    arrows = []
    for k in range(3):
        if not axis_names[k]:
            name = None
        elif label:
            name = f"${axis_names[k]}_{{{label}}}$"
        else:
            name = f"${axis_names[k]}$"
        arrows.append(draw_vector(ax, scale * matrix[:, k], origin=start, color=colors[k], label=name,
                                  linestyle=linestyle, linewidth=linewidth, alpha=alpha, label_offset=1.12))
    return arrows


def circle_points(normal: ArrayLike, radius: float = 1.0, center: ArrayLike = (0.0, 0.0, 0.0), start: ArrayLike | None = None, angle: float = 2 * np.pi,
                  num: int = 100) -> NDArray[np.float64]:
    """Points ``(num, 3)`` of a circle (or an arc of ``angle`` radians) about the unit ``normal``.

    The arc starts at ``center + radius * u`` with ``u`` the part of ``start`` perpendicular to ``normal``
    (any perpendicular direction when ``start`` is None) and turns counter-clockwise seen from the tip of
    ``normal`` (right-hand rule): point(t) = center + radius (cos t u + sin t (n x u)).
    Example Input: ``circle_points([0, 0, 1], angle=np.pi / 2, num=3)``;
    Output: ``[[1, 0, 0], [0.707, 0.707, 0], [0, 1, 0]]``.
    """
    n = _as_vector(normal, 3, "normal")
    length = np.linalg.norm(n)
    if length == 0:
        raise ValueError("normal must be a non-zero vector, got [0, 0, 0]")
    n = n / length
    c = _as_vector(center, 3, "center")
    if start is None:
        helper = np.eye(3)[np.argmin(np.abs(n))]
    else:
        helper = _as_vector(start, 3, "start")
    u = helper - np.dot(helper, n) * n
    if np.linalg.norm(u) < 1e-12:
        raise ValueError(f"start must not be parallel to normal, got start={helper}, normal={n}")
    u = u / np.linalg.norm(u)
    w = np.cross(n, u)
    t = np.linspace(0.0, angle, num)[:, None]
    points: NDArray[np.float64] = c + radius * (np.cos(t) * u + np.sin(t) * w)
    return points


def draw_circle(ax: Axes3D, normal: ArrayLike, radius: float = 1.0, center: ArrayLike = (0.0, 0.0, 0.0), color: str = GREY,
                linewidth: float = 1.5, linestyle: str = "-", alpha: float = 1.0, **kwargs: Any) -> Line2D:
    """Draw the full circle of ``radius`` about ``normal`` on a 3D axes (a gimbal ring, a rotation orbit).

    Example Input: ``draw_circle(ax, R[:, 2], radius=1.0)``; Output: the ring perpendicular to R's z axis.
    """
    points = circle_points(normal, radius=radius, center=center)
    line: Line2D
    (line,) = ax.plot(points[:, 0], points[:, 1], points[:, 2], color=color, linewidth=linewidth,
                      linestyle=linestyle, alpha=alpha, **kwargs)
    return line


def draw_arc(ax: Axes3D, axis: ArrayLike, start: ArrayLike, angle: float, radius: float = 0.5,
             center: ArrayLike = (0.0, 0.0, 0.0), color: str = BLACK,
             label: str | None = None, linewidth: float = 1.5, arrow: bool = True) -> Line2D:
    """Draw the arc of ``angle`` radians about ``axis`` starting towards ``start``, with an arrow head.

    Marks a rotation angle: e.g. ``draw_arc(ax, [1, 0, 0], [0, 1, 0], np.pi / 6, label=r"$30^\\circ$")``.
    Output: the Line3D of the arc (its last point is the start direction turned by ``angle``).
    """
    points = circle_points(axis, radius=radius, center=center, start=start, angle=angle, num=60)
    line: Line2D
    (line,) = ax.plot(points[:, 0], points[:, 1], points[:, 2], color=color, linewidth=linewidth)
    if arrow and abs(angle) > 1e-9:
        tangent = points[-1] - points[-2]
        head = 0.15 * radius * tangent / np.linalg.norm(tangent)
        ax.quiver(*(points[-1] - head), *head, color=color, linewidth=linewidth, arrow_length_ratio=1.0)
    if label:
        middle = points[len(points) // 2]
        offset = _as_vector(center, 3, "center")
        ax.text(*(offset + 1.25 * (middle - offset)), label, color=color, fontsize=10, ha="center",
                va="center")
    return line


def finish(fig: Figure) -> Figure:
    """Final touch before a figure is shown: an opaque white background whatever the style in force.

    (The notebook's inline backend already crops to the drawn content, so no layout call is needed.)
    Example Input: ``finish(fig)``; Output: the same figure, ``fig.get_facecolor() == (1, 1, 1, 1)``.
    """
    fig.patch.set_facecolor("white")
    fig.patch.set_alpha(1.0)
    return fig

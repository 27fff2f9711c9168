"""The figures against time: ``states.png`` (the paper's Figs. 6 and 8), ``tracking.png`` (the
experiment's errors) and the comparison's bar chart.
"""

from __future__ import annotations

import math

import numpy as np

from asvtraj.output.style import (
    BLUE,
    GREEN,
    PLANNED,
    SAILED,
    VERMILION,
    drawn_entries,
    plt,
    styled,
)
from asvtraj.pipeline import PlanResult

MIN_HEADING_SPAN_DEG = 10.0  # the heading axis spans at least this much
SURGE, SWAY, YAW = BLUE, GREEN, VERMILION  # Okabe-Ito: never confused, colour-blind or not
STILL_SPEED = 0.05  # m/s over ground below which the boat is drawn as holding station


def _ground_velocity(x: np.ndarray, current: tuple[float, float]) -> np.ndarray:
    """(n, 2) east and north velocity over ground of states ``x`` (u, v through the water)."""
    c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
    return np.column_stack([c * x[:, 3] - s * x[:, 4] + current[0],
                            s * x[:, 3] + c * x[:, 4] + current[1]])


SEGMENT_LINES_UP_TO = 60  # boundaries drawn as lines; more are ticked along each axis' foot


def align_zero(left: plt.Axes, right: plt.Axes) -> None:
    """Widen the y-limits of a twin pair so that 0 is at the same height on both (a zero
    yaw rate reads off the same line as a zero speed); limits only grow."""
    spans = []
    for ax in (left, right):
        low, high = ax.get_ylim()
        spans.append((max(-low, 0.0), max(high, 0.0)))
    shares = [neg / (neg + pos) for neg, pos in spans if neg + pos > 0]
    if not shares:
        return
    share = max(shares) if max(shares) < 1.0 else min(shares) if min(shares) > 0.0 else 0.5
    for ax, (neg, pos) in zip((left, right), spans, strict=True):
        if share in (0.0, 1.0):  # both wholly above (below) zero: zero is each one's edge
            ax.set_ylim(-neg, pos)
            continue
        size = max(neg / share, pos / (1.0 - share))  # the least range holding both sides
        ax.set_ylim(-share * size, (1.0 - share) * size)


def _legend_above(ax: plt.Axes, handles=None, labels=None, columns: int = 4) -> None:  # noqa: ANN001
    """A compact legend in a row above ``ax``: it never covers a curve."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncols=columns,
              frameon=False, borderaxespad=0.15, columnspacing=1.2, handlelength=1.6)


def _segment_marks(axes, boundaries: list[float]) -> str:  # noqa: ANN001
    """Where segments meet: light dotted lines up to :data:`SEGMENT_LINES_UP_TO`, short
    ticks along each axis' foot above (hundreds of lines merge into black bands). Return how
    the title names them."""
    dense = len(boundaries) > SEGMENT_LINES_UP_TO
    for a in axes:  # one collection per axis, not a line per boundary: many segments draw fast
        a.vlines(boundaries, 0.0, 0.035 if dense else 1.0, transform=a.get_xaxis_transform(),
                 colors="#6f6f6f" if dense else "#9e9e9e", linestyles="-" if dense else ":",
                 linewidth=0.5 if dense else 0.7, zorder=0.5)
    return "boundaries ticked along each axis' foot" if dense else "boundaries dotted"


@styled
def states_figure(result: PlanResult) -> plt.Figure:
    """psi; u, v, r; accelerations; tau_u, tau_r; F1, F2 against time, with segment boundaries
    and bounds (dashed); each panel's legend in a row above it."""
    s = result.scenario
    traj = result.back.trajectory
    lim, v = s.limits, s.vessel
    t, x, F, tau = traj.dense(8)  # noqa: N806
    seg, tk, xk, Fk, xdot, tauk = traj.knots()  # noqa: N806
    fig, axes = plt.subplots(5, 1, figsize=(8.0, 11.0), sharex=True, layout="constrained")
    ax = axes[0]
    heading = np.degrees(x[:, 2])
    ax.plot(t, heading, color="#762a83")
    ax.set_ylabel("heading psi, deg")
    ax.ticklabel_format(axis="y", useOffset=False)  # no "+1e-13" that makes noise look big
    middle, span = 0.5 * (heading.max() + heading.min()), heading.max() - heading.min()
    if span < MIN_HEADING_SPAN_DEG:
        ax.set_ylim(middle - MIN_HEADING_SPAN_DEG / 2, middle + MIN_HEADING_SPAN_DEG / 2)
    ax = axes[1]
    ax.plot(t, x[:, 3], color=SURGE, label="u (surge, through the water)")
    ax.plot(t, x[:, 4], color=SWAY, label="v (sway)")
    current = s.environment.current
    if any(current):  # in a current, u < 0 at rest over ground is the water going by
        over = x[:, 3] + current[0] * np.cos(x[:, 2]) + current[1] * np.sin(x[:, 2])
        ax.plot(t, over, color=SURGE, linestyle=":", linewidth=1.0,
                label="u over ground, along the heading")
        still = np.hypot(*_ground_velocity(x, current).T) < STILL_SPEED
        if still.any():
            ax.fill_between(t, 0.0, 1.0, where=still, transform=ax.get_xaxis_transform(),
                            color="#bdbdbd", alpha=0.35, linewidth=0,
                            label="holding station over ground")
    for bounds, colour, style, name in ((lim.surge, SURGE, "--", "surge limits"),
                                        (lim.sway, SWAY, "-.", "sway limits")):
        for k, bound in enumerate(bounds):
            ax.axhline(bound, color=colour, linestyle=style, linewidth=0.7, alpha=0.7,
                       label=name if k == 0 else None)
    ax.set_ylabel("velocity, m/s")
    twin = ax.twinx()
    twin.plot(t, np.degrees(x[:, 5]), color=YAW, label="r (yaw rate)")
    twin.set_ylabel("r, deg/s", color=YAW)
    twin.tick_params(axis="y", colors=YAW)
    for k, bound in enumerate(lim.yaw_rate):
        twin.axhline(math.degrees(bound), color=YAW, linestyle=(0, (1, 2)), linewidth=0.8,
                     alpha=0.7, label="yaw-rate limits" if k == 0 else None)
    align_zero(ax, twin)
    ax.axhline(0.0, color="#404040", linewidth=0.5, zorder=0.6)
    handles, labels = ax.get_legend_handles_labels()
    twin_handles, twin_labels = twin.get_legend_handles_labels()
    _legend_above(twin, handles + twin_handles, labels + twin_labels)
    ax = axes[2]
    ax.plot(tk, xdot[:, 3], color=SURGE, label="u_dot, m/s^2")
    ax.plot(tk, xdot[:, 4], color=SWAY, label="v_dot, m/s^2")
    ax.plot(tk, np.degrees(xdot[:, 5]) / 10.0, color=YAW, label="r_dot / 10, deg/s^2")
    ax.set_ylabel("acceleration")
    _legend_above(ax)
    ax = axes[3]
    ax.plot(t, tau[:, 0], color=BLUE, label="tau_u, N")
    ax.plot(t, tau[:, 1], color=VERMILION, label="tau_r, N m")
    ax.set_ylabel("control input")
    _legend_above(ax)
    ax = axes[4]
    ax.plot(t, F[:, 0], color=BLUE, label="F1 (starboard)")
    ax.plot(t, F[:, 1], color=VERMILION, label="F2 (port)")
    for k, bound in enumerate((v.thrust_min, v.thrust_max)):
        ax.axhline(bound, color="grey", linestyle="--", linewidth=0.7,
                   label="thrust limits" if k == 0 else None)
    ax.set_ylabel("thrust, N")
    ax.set_xlabel("time, s")
    _legend_above(ax)
    marks = _segment_marks(axes, [sg.t[0] for sg in traj.segments[1:]])
    for a in axes:
        a.grid(True, linewidth=0.3, alpha=0.5)
    axes[0].set_xlim(t[0], t[-1])
    fig.suptitle(f"{s.name} - {result.objective}: states and inputs "
                 f"({len(traj.segments)} segments, {marks})")
    return fig


def _mean_sd(value: float, sd: float | None) -> str:
    """``value`` to 3 significant digits and its spread to the same decimals (or "< 0.001"
    where that rounds to 0): "0.409 ± <0.001", not "0.409 ± 6.8e-05"."""
    decimals = max(0, 2 - int(math.floor(math.log10(abs(value))))) if value else 2
    text = f"{value:.{decimals}f}"
    if not sd:
        return text
    if round(sd, decimals) == 0:
        return f"{text} ± <{10.0 ** -decimals:.{decimals}f}"
    return f"{text} ± {sd:.{decimals}f}"


@styled
def bar_chart(entries: list[dict], title: str) -> plt.Figure:
    """The comparison chart: one bar per run (or per scenario across seeds: the mean, with
    the standard deviation as an error bar) for each headline metric; quoted rows hatched;
    failed runs named in place of their bars; the legend under the chart."""
    metrics = (("avg_speed", "average speed, m/s"),
               ("min_obstacle_distance", "min obstacle distance, m"),
               ("min_hull_clearance", "min hull clearance, m"),
               ("avg_control_input", "average control input"), ("total_time", "total time, s"))
    labels = [e["label"] for e in entries]
    fig, axes = plt.subplots(1, len(metrics), figsize=(16.0, 0.42 * len(entries) + 1.9),
                             sharey=True, layout="constrained")
    y = np.arange(len(entries))
    colours = {"min_control": GREEN, "min_acceleration": BLUE}
    for ax, (key, name) in zip(axes, metrics, strict=True):
        for i, entry in enumerate(entries):
            value = entry.get(key)
            if entry.get("failed"):
                ax.text(0.02, i, entry["failed"], va="center", fontsize=7, color="#b2182b",
                        transform=ax.get_yaxis_transform())
                continue
            if value is None:
                continue
            colour = "#bdbdbd" if entry.get("quoted") else colours.get(entry.get("objective"),
                                                                       "#737373")
            sd = entry.get(key + "_sd")
            kind = "quoted from the papers" if entry.get("quoted") else \
                entry.get("objective") or "_"
            bars = ax.barh(i, float(value), color=colour, edgecolor="black", linewidth=0.4,
                           hatch="//" if entry.get("quoted") else None, xerr=sd,
                           capsize=2 if sd else 0, height=0.7)
            bars.patches[0].set_label(kind)  # the bar itself carries the legend's name
            ax.text(float(value) + (sd or 0.0), i, " " + _mean_sd(float(value), sd),
                    va="center", fontsize=7)
        ax.set_title(name)
        ax.grid(True, axis="x", linewidth=0.3, alpha=0.5)
        ax.margins(x=0.45)
        ax.set_xlim(left=0.0)
    axes[0].set_yticks(y, labels, fontsize=7)
    axes[0].set_ylim(len(entries) - 0.5, -0.5)  # first row on top, every row whole
    handles, names = drawn_entries(axes)  # what the bars are, as drawn
    if handles:  # under the last panel, clear of every bar and every failure's word
        axes[-1].legend(handles, names, loc="upper right", bbox_to_anchor=(1.0, -0.08 * 6 /
                        max(len(entries), 3)), ncols=len(handles), frameon=False)
    fig.suptitle(title)
    return fig


@styled
def tracking_figure(result: PlanResult) -> plt.Figure:
    """Errors of the simulated runs against time: distance to the planned path (cross-track),
    to the plan's position at the same time, heading error, and the thrusts commanded."""
    e = result.experiment
    fig, axes = plt.subplots(4, 1, figsize=(8.5, 9.5), sharex=True)
    for run, colour, label in ((e.closed, SAILED, "closed loop"),
                               (e.open, "#737373", "open-loop replay")):
        axes[0].plot(run.t, run.cross_track, color=colour, label=label)
        axes[1].plot(run.t, run.tracking_error, color=colour, label=label)
        axes[2].plot(run.t, np.degrees(run.heading_error), color=colour, label=label)
    axes[3].plot(e.closed.t, e.closed.thrust[:, 0], color=SAILED, label="F1 sailed")
    axes[3].plot(e.closed.t, e.closed.thrust[:, 1], color="#67a9cf", label="F2 sailed")
    _, planned_f, _ = result.back.trajectory.sample(np.clip(e.closed.t,
                                                            result.back.trajectory.t_start,
                                                            result.back.trajectory.t_end))
    axes[3].plot(e.closed.t, planned_f[:, 0], color=PLANNED, linestyle="--", linewidth=0.8,
                 label="F1 planned")
    axes[3].plot(e.closed.t, planned_f[:, 1], color="#a6d96a", linestyle="--", linewidth=0.8,
                 label="F2 planned")
    names = ("cross-track error, m", "error to the planned position, m",
             "heading error, deg", "thrust, N")
    for ax, name in zip(axes, names, strict=True):
        ax.set_ylabel(name, fontsize=8)
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_yscale("symlog", linthresh=0.01)
    axes[1].set_yscale("symlog", linthresh=0.01)
    axes[-1].set_xlabel("time, s")
    m = e.closed.metrics
    env = e.boat.current
    axes[0].set_title(f"{result.scenario.name} - {result.objective}: tracking on the "
                      f"{e.boat.name} model, current ({env[0]:.2f}, {env[1]:.2f}) m/s\n"
                      f"closed loop: max cross-track {m.max_cross_track:.3f} m, final "
                      f"error {m.final_position_error:.3f} m; open loop: max "
                      f"{e.open.metrics.max_cross_track:.2f} m", fontsize=9)
    fig.tight_layout()
    return fig

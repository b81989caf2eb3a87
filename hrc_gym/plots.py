"""Paper-style figures (Shi & Hu, Figs. 3, 6, 7, 8) from episode records.

An *episode record* is ``{"meta": {...}, "steps": {key: np.ndarray over T steps}}`` (meta:
``scenario``, ``filter`` in {"tvzcbf", "ssm", "none"}, ``seed``, ``dt``, ``F_c``, ``k``,
``capsule_names``, optional ``p_g``; steps: ``time``, ``contact_force``, ``distances``,
``approach_velocity``, ``v_bar``, ``barrier_h``, ``ee_pos``, ``p_d``, ``ctrl_p_d``,
``hand_pos``, ``F_h``, ``T_h``; any may be missing).

Every ``plot_*`` function writes ONE PNG to ``out`` and returns its path (``str``).
Missing-data rule: if the data a figure is *about* is absent (e.g. no ``barrier_h`` for
:func:`plot_barriers`, no ``ee_pos`` for :func:`plot_guiding`), nothing is written and
``None`` is returned; missing *overlays* (``p_g``, ``ctrl_p_d``, ``p_d``, ``F_c``, hand
distance, ``time``) are silently skipped (``time`` falls back to ``arange(T) * dt``).

Rendering uses ``matplotlib.figure.Figure`` with the Agg canvas directly, so pyplot and
the global backend are never touched (safe headless and alongside interactive sessions).
"""

from __future__ import annotations

import os

import numpy as np

__all__ = [
    "FILTER_LABELS",
    "FILTER_COLORS",
    "filter_label",
    "filter_color",
    "plot_boundary",
    "plot_phase_portrait",
    "plot_contact_forces",
    "plot_barriers",
    "plot_guiding",
    "plot_tracking",
]

FILTER_LABELS = {
    "tvzcbf": "proposed (TV-ZCBF)",
    "ssm": "method II (SSM)",
    "none": "method I (none)",
}
FILTER_COLORS = {"tvzcbf": "tab:blue", "ssm": "tab:orange", "none": "tab:red"}
_AXES = ("x", "y", "z")


def filter_label(name) -> str:
    """Display name of a filter key (unknown keys are shown as-is)."""
    return FILTER_LABELS.get(str(name), str(name))


def filter_color(name) -> str:
    """Consistent colour per filter key (unknown keys: grey)."""
    return FILTER_COLORS.get(str(name), "tab:gray")


# ----------------------------------------------------------------------------- helpers
def _figure(nrows=1, ncols=1, figsize=(6.4, 4.8), sharex=False):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
    return fig, axs.ravel()


def _save(fig, out) -> str:
    out = os.fspath(out)
    parent = os.path.dirname(out)
    if parent:
        os.makedirs(parent, exist_ok=True)
    fig.savefig(out, format="png")
    return out


def _meta(record) -> dict:
    return dict(record.get("meta") or {})


def _step(record, key, ndim=None):
    """``steps[key]`` as a float array (``None`` if missing/empty/wrong rank)."""
    val = (record.get("steps") or {}).get(key)
    if val is None:
        return None
    arr = np.asarray(val, dtype=float)
    if arr.size == 0 or (ndim is not None and arr.ndim != ndim):
        return None
    return arr


def _time(record, n):
    """(time array of length ``n``, x-axis label)."""
    t = _step(record, "time", ndim=1)
    if t is not None and len(t) >= n:
        return t[:n], "time t (s)"
    dt = _meta(record).get("dt")
    if dt is not None and np.isfinite(dt) and dt > 0:
        return np.arange(n) * float(dt), "time t (s)"
    return np.arange(n, dtype=float), "step"


def _title(fig, record, what):
    m = _meta(record)
    bits = [what]
    if m.get("scenario") is not None:
        bits.append(f"scenario {m['scenario']}")
    if m.get("filter") is not None:
        bits.append(filter_label(m["filter"]))
    if m.get("seed") is not None:
        bits.append(f"seed {m['seed']}")
    fig.suptitle(" | ".join(bits), fontsize=10)


def _nearest(record):
    """(d, v) of the capsule nearest to the hand at each step, or ``None``."""
    dist = _step(record, "distances", ndim=2)
    vel = _step(record, "approach_velocity", ndim=2)
    if dist is None or vel is None or dist.shape[1] != vel.shape[1]:
        return None
    n = min(len(dist), len(vel))
    dist, vel = dist[:n], vel[:n]
    idx = np.argmin(np.where(np.isfinite(dist), dist, np.inf), axis=1)
    rows = np.arange(n)
    return dist[rows, idx], vel[rows, idx]


# ----------------------------------------------------------------------------- figures
def plot_boundary(boundary, out, d_max=0.6):
    """Fig. 3: v̄_c, v̄_b(d) = -sqrt(2 a_b d), safe region v >= min(v̄_c, v̄_b) (grey) and
    the smooth eq. (13) boundary with its region v >= v̄(d) (yellow), d in [-0.05, d_max]."""
    d = np.linspace(-0.05, float(d_max), 600)
    v_c = float(boundary.v_c)
    v_b = -np.sqrt(2.0 * float(boundary.a_b) * np.maximum(d, 0.0))
    v_min = np.minimum(v_c, v_b)
    v_s = np.asarray(boundary.v_bar(d), dtype=float)
    top = 0.1 * max(1.0, abs(v_c))
    fig, (ax,) = _figure()
    ax.fill_between(d, v_min, top, color="0.7", label=r"$v \geq \min(\bar v_c, \bar v_b)$")
    ax.fill_between(d, v_s, top, color="gold", alpha=0.6, label=r"$v \geq \bar v(d)$, eq. (13)")
    ax.axhline(v_c, color="tab:green", ls="--", label=rf"$\bar v_c$ = {v_c:.3f} m/s")
    pos = d >= 0
    ax.plot(d[pos], v_b[pos], color="tab:purple", ls="--", label=r"$\bar v_b(d)=-\sqrt{2a_b d}$")
    ax.plot(d, v_s, color="k", lw=2, label=r"$\bar v(d)$ (smooth)")
    ax.axvline(float(boundary.d_switch), color="0.4", ls=":", lw=1,
               label=rf"$d_s=\bar v_c^2/(2a_b)$ = {float(boundary.d_switch):.3f} m")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlim(d[0], d[-1])
    ax.set_ylim(min(v_min.min(), v_s.min()) * 1.1, top)
    ax.set_xlabel("human-robot distance d (m)")
    ax.set_ylabel("approach velocity v (m/s)")
    ax.set_title(rf"Velocity boundaries ($a_b$ = {float(boundary.a_b):g} m/s$^2$)", fontsize=10)
    ax.legend(fontsize=8, loc="lower left")
    return _save(fig, out)


def plot_phase_portrait(records, boundary, out):
    """Fig. 8(a): (d, v) path of the capsule nearest to the hand, one curve per record,
    plus v̄(d). Records without ``distances``/``approach_velocity`` are skipped; ``None``
    if no record is usable."""
    paths = [(r, p) for r in records if (p := _nearest(r)) is not None]
    if not paths:
        return None
    fig, (ax,) = _figure()
    d_all = np.concatenate([p[0] for _, p in paths])
    d_all = d_all[np.isfinite(d_all)]
    hi = max(float(d_all.max()) if d_all.size else 0.6, 0.1)
    lo = min(float(d_all.min()) if d_all.size else 0.0, -0.05)
    dd = np.linspace(lo, hi, 400)
    ax.plot(dd, np.asarray(boundary.v_bar(dd), dtype=float), color="k", lw=2, label=r"$\bar v(d)$")
    for rec, (d, v) in paths:
        f = _meta(rec).get("filter")
        c = filter_color(f)
        ax.plot(d, v, color=c, lw=1.5, label=filter_label(f))
        ax.plot(d[0], v[0], "o", color=c, ms=5)
        ax.plot(d[-1], v[-1], "s", color=c, ms=5)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("distance d of nearest link (m)")
    ax.set_ylabel("approach velocity v (m/s)")
    scen = _meta(paths[0][0]).get("scenario")
    ax.set_title("Phase portrait" + (f" | scenario {scen}" if scen is not None else "")
                 + " (o start, ■ end)", fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out)


def plot_contact_forces(records, out):
    """Fig. 8(b): contact force vs time per record, horizontal line at meta ``F_c``.
    ``None`` if no record has ``contact_force``."""
    usable = [(r, f) for r in records if (f := _step(r, "contact_force", ndim=1)) is not None]
    if not usable:
        return None
    fig, (ax,) = _figure()
    xlabel, f_cs = "time t (s)", set()
    for rec, force in usable:
        t, xlabel = _time(rec, len(force))
        f = _meta(rec).get("filter")
        ax.plot(t, force, color=filter_color(f), lw=1.5, label=filter_label(f))
        if _meta(rec).get("F_c") is not None:
            f_cs.add(float(_meta(rec)["F_c"]))
    for F_c in sorted(f_cs):
        ax.axhline(F_c, color="k", ls="--", lw=1, label=rf"$F_c$ = {F_c:g} N")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("contact force (N)")
    scen = _meta(usable[0][0]).get("scenario")
    ax.set_title("Contact forces" + (f" | scenario {scen}" if scen is not None else ""), fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out)


def plot_barriers(record, out, links=("wrist_1", "wrist_2", "wrist_3", "gripper")):
    """Fig. 6(a): TV-ZCBF h_i(t) of ``links`` (one axes), line at h = 0. Links not in
    ``capsule_names`` are skipped; ``None`` if ``barrier_h`` is missing or no link matches."""
    h = _step(record, "barrier_h", ndim=2)
    if h is None:
        return None
    names = list(_meta(record).get("capsule_names") or [])
    if not names and h.shape[1] == len(links):
        names = list(links)
    cols = [(ln, names.index(ln)) for ln in links if ln in names and names.index(ln) < h.shape[1]]
    if not cols:
        return None
    t, xlabel = _time(record, len(h))
    fig, (ax,) = _figure()
    for ln, j in cols:
        ax.plot(t, h[:, j], lw=1.5, label=rf"$h$ ({ln})")
    ax.axhline(0.0, color="k", ls="--", lw=1, label="h = 0")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"TV-ZCBF $h_i = v_i - \bar v_i$ (m/s)")
    ax.legend(fontsize=8)
    _title(fig, record, "TV-ZCBFs")
    return _save(fig, out)


def _xyz_axes(fig_axs, record, ee, t):
    """Shared per-axis drawing of ee_pos / p_d / ctrl_p_d for Figs. 6(b), 7(a)."""
    p_d = _step(record, "p_d", ndim=2)
    ctrl = _step(record, "ctrl_p_d", ndim=2)
    n = len(ee)
    for i, ax in enumerate(fig_axs[:3]):
        ax.plot(t, ee[:, i], color="tab:blue", lw=1.5, label=r"EE $p_e$")
        if p_d is not None and len(p_d) >= n and p_d.shape[1] > i:
            ax.plot(t, p_d[:n, i], color="tab:red", lw=1.2, label=r"task $p_d$")
        if ctrl is not None and len(ctrl) >= n and ctrl.shape[1] > i:
            ax.plot(t, ctrl[:n, i], color="tab:green", ls="--", lw=1.2, label=r"modified $p_d$")
        ax.set_ylabel(f"{_AXES[i]} (m)")


def plot_guiding(record, out):
    """Fig. 7(a): x, y, z of ee_pos vs task p_d, ctrl_p_d (dashed) and meta p_g (dotted
    horizontal line) over time. ``None`` if ``ee_pos`` is missing."""
    ee = _step(record, "ee_pos", ndim=2)
    if ee is None or ee.shape[1] < 3:
        return None
    t, xlabel = _time(record, len(ee))
    fig, axs = _figure(3, 1, figsize=(6.4, 7.2), sharex=True)
    _xyz_axes(axs, record, ee, t)
    p_g = _meta(record).get("p_g")
    p_g = None if p_g is None else np.asarray(p_g, dtype=float).ravel()
    for i, ax in enumerate(axs):
        if p_g is not None and p_g.size > i:
            ax.axhline(p_g[i], color="k", ls=":", lw=1.2, label=r"goal $p_g$")
        ax.legend(fontsize=7, loc="best")
    axs[-1].set_xlabel(xlabel)
    _title(fig, record, "Hand-guiding: EE position")
    return _save(fig, out)


def plot_tracking(record, out):
    """Fig. 6(b): x, y, z of ee_pos vs p_d over time, plus a 4th subplot with the minimum
    hand-robot distance (min over capsules of ``distances``) when available. ``None`` if
    ``ee_pos`` is missing."""
    ee = _step(record, "ee_pos", ndim=2)
    if ee is None or ee.shape[1] < 3:
        return None
    dist = _step(record, "distances", ndim=2)
    if dist is not None and len(dist) < len(ee):
        dist = None
    t, xlabel = _time(record, len(ee))
    nrows = 3 if dist is None else 4
    fig, axs = _figure(nrows, 1, figsize=(6.4, 2.2 * nrows + 0.6), sharex=True)
    _xyz_axes(axs, record, ee, t)
    for ax in axs[:3]:
        ax.legend(fontsize=7, loc="best")
    if dist is not None:
        d = dist[: len(ee)]
        d_min = np.min(np.where(np.isfinite(d), d, np.inf), axis=1)
        axs[3].plot(t, np.where(np.isfinite(d_min), d_min, np.nan), color="tab:purple", lw=1.5)
        axs[3].axhline(0.0, color="k", ls="--", lw=1)
        axs[3].set_ylabel("min hand\ndistance (m)")
    axs[-1].set_xlabel(xlabel)
    _title(fig, record, "EE tracking")
    return _save(fig, out)

"""What each figure must show: the cases it was asked to compare, and those cases' data.

Every check takes the Figure a render function returned, the case-matrix entries
it compares (as the rule passes them) and the files of those cases, and fails when
a panel names another case or shows data that is not its case's. 3D views are
told apart by :func:`stamp_renders`: each render carries, in its corner pixel, the
number of particles it drew, which the check compares with the named case's file.
Used on the synthetic study (tests/unit/test_plotting.py) and on the smoke study
(tests/integration/test_figures_only.py).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pytest
from cathode_dem.figures import property_axes, render3d
from cathode_dem.figures.microstructure import cut_open
from cathode_dem.figures.sweep import SWEEP_PROPERTIES
from cathode_dem.io import read_json
from cathode_dem.section.filament import read_section_h5
from cathode_dem.simulate.snapshots import read_snapshot, snapshot_count
from cathode_dem.vocabulary import PARTICLE_PAIRS
from matplotlib.figure import Figure
from PIL import Image

Paths = Sequence[str | Path]
#: What the axis label of each property must name.
QUANTITY_WORDS = {
    "porosity": "Porosity",
    "electrical_conductivity": "Conductivity",
    "effective_diffusivity": "D_\\mathrm{eff}",
    "tortuosity_factor": "Tortuosity",
    "macmullin_number": "MacMullin",
    "bc_coordination_number": "coordination",
}


def stamp_renders(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make every 3D render carry the number of particles it drew in its corner pixel."""
    real = render3d.render_particles

    def render(x, *args, **kwargs):
        image = np.array(real(x, *args, **kwargs))
        n = len(np.asarray(x).reshape(-1, 3))
        image[0, 0] = ((n >> 16) & 255, (n >> 8) & 255, n & 255)
        return image

    monkeypatch.setattr(render3d, "render_particles", render)


def drawn(ax) -> int:
    """Particles drawn in an image panel, from the stamp of :func:`stamp_renders`."""
    r, g, b = (int(v) for v in np.asarray(ax.images[0].get_array())[0, 0, :3])
    return (r << 16) | (g << 8) | b


def label(case: dict) -> str:
    """How a figure must name a case: ``"C: description"`` from the case matrix."""
    return f"{case['case']}: {case['description']}" if case.get("description") else case["case"]


def unwrap(text: str) -> str:
    """Text with its line breaks (of wrapped labels) undone."""
    return " ".join(text.split())


def titled(ax) -> str:
    """A panel's title without its panel letter."""
    return unwrap(re.sub(r"^\([a-z]\)\s*", "", ax.get_title()))


def texts(ax) -> list[str]:
    return [unwrap(t.get_text()) for t in ax.texts]


def curve(ax, name: str):
    """The line labelled ``name`` in ``ax`` (exactly one)."""
    lines = [line for line in ax.get_lines() if line.get_label() == name]
    assert len(lines) == 1, f"{len(lines)} lines labelled {name!r}"
    return lines[0]


def snapshots_of(path: str | Path) -> list[dict]:
    return [read_snapshot(path, i) for i in range(snapshot_count(path))]


def assert_saved(pdf: Path, png: Path, vector_only: bool = False) -> None:
    """PDF (no raster image if ``vector_only``) and a 300 dpi PNG were written."""
    head = Path(pdf).read_bytes()
    assert head.startswith(b"%PDF")
    if vector_only:
        assert b"/Subtype /Image" not in head
    with Image.open(png) as im:
        assert im.info["dpi"] == pytest.approx((300, 300), abs=0.5)


def assert_catches_a_swap(check: Callable, fig: Figure, cases: list[dict], *files: list) -> None:
    """``check`` fails if the first two cases had swapped data, or swapped names, in ``fig``."""
    swap = [1, 0, *range(2, len(cases))]
    with pytest.raises(AssertionError):
        check(fig, cases, *([f[i] for i in swap] for f in files))
    with pytest.raises(AssertionError):
        check(fig, [cases[i] for i in swap], *([f[i] for i in swap] for f in files))


def check_mixing(fig: Figure, cases: list[dict], snapshots: Paths, structures: Paths) -> None:
    """Fig. 3: column k names case k, renders its snapshot at its RDF time, plots its RDFs."""
    n = len(cases)
    images, rdf_axes = fig.axes[:n], fig.axes[n : 2 * n]
    assert [titled(ax) for ax in images] == [label(c) for c in cases]
    for image, ax, snap_path, structure_path in zip(
        images, rdf_axes, snapshots, structures, strict=True
    ):
        rdf = read_json(structure_path)["rdf"]
        snaps = snapshots_of(snap_path)
        snap = min(snaps, key=lambda s: abs(float(s["time"]) - rdf["time"]))
        assert f"t = {float(snap['time']) * 1e3:.3g} ms" in texts(image)
        assert drawn(image) == len(snap["id"])
        shown = [ln.get_label() for ln in ax.get_lines() if not ln.get_label().startswith("_")]
        assert shown == [p for p in PARTICLE_PAIRS if p in rdf]
        for pair in shown:
            line = curve(ax, pair)
            np.testing.assert_allclose(line.get_xdata(), np.asarray(rdf["r"]) * 1e6)
            np.testing.assert_array_equal(line.get_ydata(), np.asarray(rdf[pair], dtype=float))


def check_filling(fig: Figure, cases: list[dict], snapshots: Paths, structures: Paths) -> None:
    """Fig. 4: row k names case k, shows its snapshots at the common times, plots its fill curve."""
    curve_ax, panels = fig.axes[0], fig.axes[1:]
    n = len(cases)
    n_views = len(panels) // n
    assert n_views >= 1 and len(panels) == n * n_views
    legend = [t.get_text() for t in curve_ax.get_legend().get_texts()]
    assert legend == [c["case"] for c in cases]
    all_snaps = [snapshots_of(p) for p in snapshots]
    shortest = min(float(s[-1]["time"]) for s in all_snaps)
    common_times = shortest * np.arange(1, n_views + 1) / n_views
    for row, (case, snaps, structure_path) in enumerate(
        zip(cases, all_snaps, structures, strict=True)
    ):
        structure = read_json(structure_path)["snapshots"]
        fill = {s["index"]: s["fill_fraction"] for s in structure}
        row_axes = panels[row * n_views : (row + 1) * n_views]
        assert label(case) in texts(row_axes[0])
        times = np.array([float(s["time"]) for s in snaps])
        for ax, t in zip(row_axes, common_times, strict=True):
            k = int(np.argmin(np.abs(times - t)))
            note = f"{times[k] * 1e3:.3g} ms, fill {100 * fill[k]:.0f} %"
            assert titled(ax) == note
            assert drawn(ax) == len(snaps[k]["id"])
        line = curve(curve_ax, case["case"])
        np.testing.assert_allclose(line.get_xdata(), [s["time"] * 1e3 for s in structure])
        np.testing.assert_allclose(line.get_ydata(), [100 * s["fill_fraction"] for s in structure])


def _bar_heights(ax) -> dict[int, float]:
    return {round(p.get_x() + 0.5 * p.get_width()): p.get_height() for p in ax.patches}


def check_microstructure(fig: Figure, cases: list[dict], sections: Paths, props: Paths) -> None:
    """Figs. 5, 6: row k names case k and shows its section; the bars are its properties."""
    n = len(cases)
    names = [c["case"] for c in cases]
    images, bars = fig.axes[:n], fig.axes[n : n + len(property_axes.FILAMENT_PROPERTIES)]
    assert [titled(ax) for ax in images] == [label(c) for c in cases]
    for ax, path in zip(images, sections, strict=True):
        sec = read_section_h5(path)
        n_am, n_bc = (int(np.sum(sec["types"] == t)) for t in (1, 2))
        assert f"{n_am} AM, {n_bc} BC particles in the section" in texts(ax)
        assert drawn(ax) == int(cut_open(sec, sec["cylinder"]).sum())
    values = [read_json(p) for p in props]
    for ax, key in zip(bars, property_axes.FILAMENT_PROPERTIES, strict=True):
        assert QUANTITY_WORDS[key] in ax.get_ylabel()
        assert [t.get_text() for t in ax.get_xticklabels()] == names
        heights = _bar_heights(ax)
        for i, p in enumerate(values):
            if p[key] is None:
                assert i not in heights, (key, names[i])
            else:
                assert heights[i] == pytest.approx(p[key], rel=1e-12), (key, names[i])
        assert set(heights) <= set(range(n))


def check_coordination(fig: Figure, cases: list[dict], props: Paths) -> None:
    """Fig. 7: bar group k is labelled with case k and its mean, and is its distribution."""
    ax = fig.axes[0]
    assert len(ax.containers) == len(cases)
    legend = [unwrap(t.get_text()) for t in fig.legends[0].get_texts()]
    for bars, case, path, shown in zip(ax.containers, cases, props, legend, strict=True):
        p = read_json(path)
        mean = p["bc_coordination_number"]
        expected = label(case) + (f"; mean {mean:.2f}" if mean is not None else "")
        assert unwrap(bars.get_label()) == shown == expected
        dist = p["bc_coordination_distribution"]
        counts = np.asarray(dist["count"], dtype=float)
        np.testing.assert_allclose([b.get_height() for b in bars], counts / counts.sum())
        centres = [b.get_x() + 0.5 * b.get_width() for b in bars]
        assert np.round(centres).tolist() == list(dist["coordination_number"])[: len(counts)]
        if mean is not None:
            assert any(line.get_xdata()[0] == pytest.approx(mean) for line in ax.get_lines())


def check_sweep(
    fig: Figure, cases: list[dict], props: Paths, parameter: str, base: str | None
) -> None:
    """Sweep trend: every property of every case against its value of ``parameter``."""
    rows = [(c[parameter], c["case"], read_json(p)) for c, p in zip(cases, props, strict=True)]
    numeric = all(isinstance(v, int | float) for v, _, _ in rows)
    rows.sort(key=lambda r: float(r[0]) if numeric else str(r[0]))
    for ax, key in zip(fig.axes, SWEEP_PROPERTIES, strict=True):
        assert QUANTITY_WORDS[key] in ax.get_ylabel()
        line = ax.get_lines()[0]
        y = [np.nan if p[key] is None else p[key] for _, _, p in rows]
        np.testing.assert_allclose(line.get_ydata(), y, rtol=1e-12)
        if numeric:
            np.testing.assert_allclose(line.get_xdata(), [float(v) for v, _, _ in rows])
        else:
            assert [t.get_text() for t in ax.get_xticklabels()] == [str(v) for v, _, _ in rows]
        if base is not None and rows[[n for _, n, _ in rows].index(base)][2][key] is not None:
            marked = curve(ax, f"base case {base}")
            k = [n for _, n, _ in rows].index(base)
            assert marked.get_ydata()[0] == pytest.approx(y[k])
            assert marked.get_xdata()[0] == pytest.approx(line.get_xdata()[k])
    title = f"Sweep of {parameter} from case {base}" if base else f"Sweep of {parameter}"
    assert fig.get_suptitle() == title

"""A sweep's space from a TOML file, and its results table written or plotted."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from biped_pin.errors import InvalidParameter

MAX_SPACE_BYTES = 1_000_000  # [B] a space file at most: a [grid] of 1000 walks is a few kB


def load_space(path: str | os.PathLike[str]) -> tuple[Any, dict[str, Any]]:
    """Read a space from TOML: a ``[grid]`` table (name = [values]) or an array of
    ``[[sample]]`` tables, and an optional ``[fixed]`` table.

    Raises:
        InvalidParameter: The file is missing, not TOML, or has neither grid nor samples.
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    p = Path(path)
    if p.exists() and not p.is_file():
        raise InvalidParameter(f"space file {str(p)!r} is not a regular file, expected a TOML file")
    if p.is_file() and p.stat().st_size > MAX_SPACE_BYTES:
        raise InvalidParameter(f"space file {str(p)!r} has {p.stat().st_size} bytes, more than a space's "
                               f"{MAX_SPACE_BYTES}")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidParameter(f"space file {str(p)!r} does not exist") from None
    except UnicodeDecodeError:
        raise InvalidParameter(f"space file {str(p)!r} is not UTF-8 text, expected a TOML file") from None
    except OSError as exc:  # a folder, no permission, a device
        raise InvalidParameter(f"space file {str(p)!r} cannot be read ({exc.strerror or exc})") from None
    except RecursionError:
        raise InvalidParameter(f"space file {str(p)!r} nests its values too deeply, expected a [grid] of lists") from None
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameter(f"space file {str(p)!r} is not valid TOML ({exc})") from None
    unknown = set(data) - {"grid", "sample", "fixed"}
    if unknown:
        raise InvalidParameter(f"{p}: unknown table(s) or key(s) {sorted(unknown)}; expected [grid] or [[sample]], "
                               "and [fixed]")
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise InvalidParameter(f"{p}: fixed = {fixed!r}, expected a [fixed] table of name = value")
    if "grid" in data and "sample" in data:
        raise InvalidParameter(f"{p}: give either [grid] or [[sample]], not both")
    if "grid" in data:
        grid = data["grid"]
        if not isinstance(grid, dict):
            raise InvalidParameter(f"{p}: grid = {grid!r}, expected a [grid] table of name = [values]")
        if not grid:
            raise InvalidParameter(f"{p}: the [grid] table is empty")
        clash = set(grid) & set(fixed)
        if clash:
            raise InvalidParameter(f"{p}: {sorted(clash)} set in both [grid] and [fixed]")
        return dict(grid), dict(fixed)
    if "sample" in data:
        samples = data["sample"]
        if not isinstance(samples, list) or not all(isinstance(s, dict) for s in samples):
            raise InvalidParameter(f"{p}: sample = {samples!r}, expected [[sample]] tables of name = value")
        for s in samples:
            clash = set(s) & set(fixed)
            if clash:
                raise InvalidParameter(f"{p}: {sorted(clash)} set in both a [[sample]] and [fixed]")
        return list(samples), dict(fixed)
    raise InvalidParameter(f"{p}: expected a [grid] table or [[sample]] tables")


def plot_metric(table, metric: str, x: str, y: str, path: str | os.PathLike[str]) -> Path:
    """A heat map of ``metric`` over parameters ``x`` and ``y`` (the mean over the
    other parameters), written as PNG whole or not at all.

    The colours are of the walks that walk: a failing walk's metric (measured up
    to its failure) is not the walk's, so it sets no colour. A cell where no walk
    walks is grey and names its verdict; a cell where some fail says how many.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from biped_pin.plots.chapter3 import save

    xs, ys, values, labels = metric_grid(table, metric, x, y)
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    mesh = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis")
    ax.imshow(np.where(np.isnan(values), 0.8, np.nan), origin="lower", aspect="auto", cmap="gray", vmin=0, vmax=1)
    for (i, j), label in labels.items():
        ax.text(j, i, label, ha="center", va="center", fontsize=8, color="black")
    ax.set_xticks(range(len(xs)), [f"{v:g}" if isinstance(v, float) else str(v) for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" if isinstance(v, float) else str(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    fig.colorbar(mesh, ax=ax, label=f"{metric} (walks that walk)")
    ax.set_title(f"{metric} over {x} and {y}; grey: no walk walks")
    return save(fig, path)


def metric_grid(table, metric: str, x: str, y: str):
    """(x values, y values, the mean ``metric`` of the walks that walk per cell (NaN where
    none does) (ny, nx), {(i, j): label} of the cells where some fail: the verdict where
    all do, "k/n fail" where some do) of :func:`plot_metric`.
    """
    import numpy as np

    for name in (metric, x, y, "completed"):
        if name not in table.columns:
            raise InvalidParameter(f"{name!r} is not a column of the results; expected one of {list(table.columns)}")
    ok = table["completed"].astype(bool)
    xs, ys = sorted(table[x].unique()), sorted(table[y].unique())
    grid = table[ok].pivot_table(index=y, columns=x, values=metric, aggfunc="mean").reindex(index=ys, columns=xs)
    labels = {}
    for i, vy in enumerate(ys):
        for j, vx in enumerate(xs):
            cell = table[(table[x] == vx) & (table[y] == vy)]
            fails = int((~cell["completed"].astype(bool)).sum())
            if fails == len(cell) and fails:
                labels[(i, j)] = str(cell["verdict"].value_counts().index[0])
            elif fails:
                labels[(i, j)] = f"{fails}/{len(cell)} fail"
    return xs, ys, np.asarray(grid.values, dtype=float), labels


def write_table(table, path: str | os.PathLike[str]) -> Path:
    """Write the results as .parquet or .csv (by the suffix), whole or not at all."""
    from biped_pin.io import atomic_path

    p = Path(path)
    if p.suffix not in (".parquet", ".csv"):
        raise InvalidParameter(f"output {str(p)!r}: expected a .parquet or .csv file")
    with atomic_path(p) as tmp:
        if p.suffix == ".parquet":
            table.to_parquet(tmp, index=False)
        else:
            table.to_csv(tmp, index=False)
    return p


__all__ = ["load_space", "metric_grid", "plot_metric", "write_table"]

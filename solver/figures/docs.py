"""``make docs``: the paper's figures (PNG) and the scorecard where a reader sees them first,
from a finished DAG's results/{scale}/ (the laptop scale by default):

* docs/figures/{name}.png for each of PAPER_FIGURES the DAG made (a run configured without
  the `high` resolution makes no Figs 9-11), resampled to at most MAX_SIDE pixels a side (a
  README shows them narrower; the twelve at the DAG's resolution hold about 8 MB), the set
  under MAX_BYTES;
* docs/figures/claims.md, the scorecard (results/{scale}/claims.csv) as a Markdown table, with
  a line naming the paper's figures not made;
* the same in README.md, between the SCORECARD_BEGIN and SCORECARD_END markers.

    python -m solver.figures.docs results/laptop docs/figures README.md
"""
import sys
from pathlib import Path

import pandas as pd
from PIL import Image

from ..io import atomic_path

PAPER_FIGURES = ["fig01_orszag_tang", "fig02_orszag_tang_divb", "fig03_blast",
                 "fig04_blast_divb", "fig05_cluster_maps", "fig06_cluster_maps_cleaned",
                 "fig07_cluster_profiles", "fig08_cluster_history", "fig09_cluster_maps_high",
                 "fig10_resistivity_profiles", "fig11_emission", "figA1_shocktube_1b"]
MAX_BYTES = 5_000_000
MAX_SIDE = 1000
SCORECARD_BEGIN = "<!-- scorecard: written by `make docs` -->"
SCORECARD_END = "<!-- end of the scorecard -->"


def markdown(card, scale, missing=()):
    """The scorecard as a Markdown table (the | in a cell escaped), after a line naming the
    figures of ``missing``."""
    cols = ["section", "claim", "paper", "ours", "verdict", "reason"]
    cell = lambda v: str(v).replace("|", "\\|")  # noqa: E731
    lines = [f"Scorecard at the `{scale}` scale ({len(card)} claims: "
             + ", ".join(f"{(card['verdict'] == v).sum()} {v}"
                         for v in dict.fromkeys(card["verdict"])) + ").", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r[c]) for c in cols) + " |" for _, r in card.iterrows()]
    if missing:
        lines = [f"Not made in this run (their runs are not configured): {', '.join(missing)}.",
                 ""] + lines
    return "\n".join(lines) + "\n"


def write(results, out, readme):
    """Copy the figures the DAG made, write claims.md and the README's table; a ValueError if
    the scorecard is missing (the DAG has not finished) or the figures exceed MAX_BYTES. Figures
    of an earlier call that this DAG did not make are removed. Returns the figures' bytes and
    count."""
    results, out, readme = Path(results), Path(out), Path(readme)
    if not (results / "claims.csv").exists():
        raise ValueError(f"make docs: run the DAG first; missing {results / 'claims.csv'}")
    pngs = [results / "figures" / f"{name}.png" for name in PAPER_FIGURES]
    missing = [p.stem for p in pngs if not p.exists()]
    pngs = [p for p in pngs if p.exists()]
    out.mkdir(parents=True, exist_ok=True)
    for p in pngs:
        with Image.open(p) as im, atomic_path(out / p.name) as tmp:
            s = min(1.0, MAX_SIDE / max(im.size))
            small = im.resize((round(im.width * s), round(im.height * s)), Image.LANCZOS)
            small.save(tmp, "PNG", optimize=True)
    total = sum((out / p.name).stat().st_size for p in pngs)
    if total > MAX_BYTES:
        raise ValueError(f"make docs: the figures hold {total / 1e6:.1f} MB, above "
                         f"{MAX_BYTES / 1e6:.0f} MB")
    for name in missing:
        (out / f"{name}.png").unlink(missing_ok=True)
    card = pd.read_csv(results / "claims.csv", keep_default_na=False)
    table = markdown(card, results.name, missing)
    with atomic_path(out / "claims.md") as tmp:
        tmp.write_text(table)
    text = readme.read_text()
    if SCORECARD_BEGIN not in text or SCORECARD_END not in text:
        raise ValueError(f"make docs: {readme} has no scorecard markers ({SCORECARD_BEGIN})")
    head, rest = text.split(SCORECARD_BEGIN, 1)
    _, tail = rest.split(SCORECARD_END, 1)
    with atomic_path(readme) as tmp:
        tmp.write_text(f"{head}{SCORECARD_BEGIN}\n{table}{SCORECARD_END}{tail}")
    return total, len(pngs)


if __name__ == "__main__":
    n, made = write(*sys.argv[1:4])
    print(f"docs: {made} of the paper's {len(PAPER_FIGURES)} figures ({n / 1e6:.1f} MB) and "
          "the scorecard")

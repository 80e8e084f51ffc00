"""``make docs``: the paper's figures (PNG) and the scorecard where a reader sees them first,
from a finished DAG's results/{scale}/ (the laptop scale by default):

* docs/figures/{name}.png for each of PAPER_FIGURES, the set under MAX_BYTES;
* docs/figures/claims.md, the scorecard (results/{scale}/claims.csv) as a Markdown table;
* the same table in README.md, between the SCORECARD_BEGIN and SCORECARD_END markers.

    python -m solver.figures.docs results/laptop docs/figures README.md
"""
import shutil
import sys
from pathlib import Path

import pandas as pd

from ..io import atomic_path

PAPER_FIGURES = ["fig01_orszag_tang", "fig02_orszag_tang_divb", "fig03_blast",
                 "fig04_blast_divb", "fig05_cluster_maps", "fig06_cluster_maps_cleaned",
                 "fig07_cluster_profiles", "fig08_cluster_history", "fig09_cluster_maps_high",
                 "fig10_resistivity_profiles", "fig11_emission", "figA1_shocktube_1b"]
MAX_BYTES = 5_000_000
SCORECARD_BEGIN = "<!-- scorecard: written by `make docs` -->"
SCORECARD_END = "<!-- end of the scorecard -->"


def markdown(card, scale):
    """The scorecard as a Markdown table (the | in a cell escaped)."""
    cols = ["section", "claim", "paper", "ours", "verdict", "reason"]
    cell = lambda v: str(v).replace("|", "\\|")  # noqa: E731
    lines = [f"Scorecard at the `{scale}` scale ({len(card)} claims: "
             + ", ".join(f"{(card['verdict'] == v).sum()} {v}"
                         for v in dict.fromkeys(card["verdict"])) + ").", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r[c]) for c in cols) + " |" for _, r in card.iterrows()]
    return "\n".join(lines) + "\n"


def write(results, out, readme):
    """Copy the figures, write claims.md and the README's table; a ValueError if a figure or
    the scorecard is missing or the figures exceed MAX_BYTES."""
    results, out, readme = Path(results), Path(out), Path(readme)
    pngs = [results / "figures" / f"{name}.png" for name in PAPER_FIGURES]
    missing = [str(p) for p in pngs if not p.exists()]
    if missing or not (results / "claims.csv").exists():
        raise ValueError(f"make docs: run the DAG first; missing {missing or results / 'claims.csv'}")
    total = sum(p.stat().st_size for p in pngs)
    if total > MAX_BYTES:
        raise ValueError(f"make docs: the figures hold {total / 1e6:.1f} MB, above "
                         f"{MAX_BYTES / 1e6:.0f} MB")
    out.mkdir(parents=True, exist_ok=True)
    for p in pngs:
        shutil.copyfile(p, out / p.name)
    card = pd.read_csv(results / "claims.csv", keep_default_na=False)
    table = markdown(card, results.name)
    with atomic_path(out / "claims.md") as tmp:
        tmp.write_text(table)
    text = readme.read_text()
    if SCORECARD_BEGIN not in text or SCORECARD_END not in text:
        raise ValueError(f"make docs: {readme} has no scorecard markers ({SCORECARD_BEGIN})")
    head, rest = text.split(SCORECARD_BEGIN, 1)
    _, tail = rest.split(SCORECARD_END, 1)
    with atomic_path(readme) as tmp:
        tmp.write_text(f"{head}{SCORECARD_BEGIN}\n{table}{SCORECARD_END}{tail}")
    return total


if __name__ == "__main__":
    n = write(*sys.argv[1:4])
    print(f"docs: {len(PAPER_FIGURES)} figures ({n / 1e6:.1f} MB) and the scorecard")

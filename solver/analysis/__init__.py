"""Analysis: snapshots in, tables (pandas DataFrames written as CSV) out; figures read the tables.

The divergence error, eq. 8 of the paper, eps_B = log10(h |div B|/|B|), has two conventions:
- ours (``divb_error``, the snapshots' ``DivBError``, every table's ``mean_log_divb_error``): h
  Monaghan's, the kernel's support 2h, as in Phantom and the Tricco & Price papers;
- the paper's (``divb_error_paper``): its code (GCD+) calls the full support h, h_G = 2h
  (../shared/notes/spmhd-methods.md), so the same field gives eps_B + log10 2 = eps_B + 0.30.
Figures and tables compared with the paper show the paper's; the rest show ours and say so."""
import numpy as np

PAPER_H = 2.0  # the paper's smoothing length in units of ours: h_G = 2h, the kernel's support


def divb_error_paper(eps_b):
    """The paper's eps_B = log10(h_G |div B|/|B|), h_G = 2h, from ours: eps_B + log10 2."""
    return np.asarray(eps_b, float) + np.log10(PAPER_H)

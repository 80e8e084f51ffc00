"""Command line: ``python -m solver {run,defaults} ...``."""
import argparse
import sys

import yaml


def _run(args):
    import numba

    from . import params as params_mod
    from .integrate import run
    from .setups import resolve

    user = params_mod.load(args.params)
    if args.threads is not None:
        user["threads"] = args.threads
    p, setup = resolve(user)
    numba.set_num_threads(min(p["threads"], numba.config.NUMBA_NUM_THREADS))
    run(p, args.out, setup.make_state)


def _defaults(args):
    from .params import settable
    from .setups import resolve

    p, _ = resolve({"setup": args.setup})
    try:
        yaml.safe_dump(settable(p), sys.stdout, sort_keys=False)
    except BrokenPipeError:  # `defaults ... | head`
        sys.stderr.close()


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m solver",
                                     description="SPMHD + N-body solver (Barnes et al. 2018 study)")
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one simulation from a parameter file")
    r.add_argument("params", help="YAML parameter file (only 'setup' is required)")
    r.add_argument("--out", required=True, help="output folder (final.h5, snapshots/, diagnostics.csv)")
    r.add_argument("--threads", type=int, help="numba threads (overrides the file)")
    r.set_defaults(func=_run)
    d = sub.add_parser("defaults", help="print every parameter of a setup with its default")
    d.add_argument("setup")
    d.set_defaults(func=_defaults)
    args = parser.parse_args(argv)
    from .integrate import RunError
    from .params import ParamError
    try:
        args.func(args)
    except ParamError as e:
        parser.exit(2, f"error: {e}\n")
    except (RunError, OSError) as e:  # what failed and where, without a traceback
        parser.exit(1, f"error: {e}\n")


if __name__ == "__main__":
    main()

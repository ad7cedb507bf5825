"""``python -m flpec``: the command line's ``run`` and ``list`` from the Python package.

``python -m flpec run SCENARIO [--out DIR] [--set KEY=VALUE]... [--no-plots] [--quiet]``
makes the library call ``flpec run`` makes (``run_to_dir``), so the folder holds the same
``trace.csv``, ``events.csv``, ``summary.json`` and ``plots/``, and the report, the warnings
and the exit status are the CLI's: 0 success, 2 bad input (a scenario, a key or a value, an
unusable ``--out``, bad usage), 1 a run that could not complete, 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from typing import List, NoReturn, Optional

from . import _core
from ._core import Scenario
from ._errors import ScenarioError, SimulationError
from ._progress import reporter


def _folder_name(name: str) -> str:
    """The scenario's name as a folder name, as the CLI makes it (``out/<this>``)."""
    safe = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".")
    return safe or "scenario"


def _rust_e(x: float) -> str:
    """``x`` as Rust's ``{:.1e}`` writes it (``1.2e-9``, not ``1.2e-09``)."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line and exit 2, as the CLI
        sys.stderr.write(f"flpec: error: {message} (see python -m flpec --help)\n")
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="python -m flpec",
        description="Simulate and control a free liquid-piston engine compressor",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser(
        "run", help="Simulate a scenario and write trace.csv, events.csv, summary.json and plots/."
    )
    r.add_argument("scenario", help="A scenario file, or a built-in name (see `list`).")
    r.add_argument("--out", help="Output folder [default: out/<scenario name>].")
    r.add_argument(
        "--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
        help="Override a key: --set piston.mass_kg=0.6 (repeatable, applied in order).",
    )
    r.add_argument("--no-plots", action="store_true", help="Do not draw the plots.")
    r.add_argument("--quiet", action="store_true", help="No progress bar and no report on stdout.")
    sub.add_parser("list", help="List the built-in scenarios.")
    return p


def _load(source: str, sets: List[str]) -> Scenario:
    """The scenario with the ``--set`` flags applied by the library exactly as the CLI's
    (TOML values, in order)."""
    base = Scenario.load(source)
    parts: tuple = base.__reduce__()[1]  # type: ignore[assignment]
    origin, text, _, loaded_from = parts
    return Scenario._from_parts(origin, text, list(sets), loaded_from)


def _run(args: argparse.Namespace) -> int:
    scenario = _load(args.scenario, args.sets)
    out = args.out or os.path.join("out", _folder_name(scenario.name))
    bar = reporter(not args.quiet and sys.stderr.isatty(), "ms", scenario.name, scale=1e3)
    try:
        summary_json, n_plots = _core.run_to_dir(
            scenario, out, not args.no_plots, bar if bar.active else None
        )
    except KeyboardInterrupt:
        bar.close()
        sys.stderr.write(f"flpec: interrupted (SIGINT); outputs in {out} are marked incomplete\n")
        return 130
    finally:
        bar.close()
    s = json.loads(summary_json)
    if not args.quiet:
        plots = f" ({n_plots} plot files)" if n_plots else ""
        print(
            f"{s['scenario']}: {'complete' if s['complete'] else 'INCOMPLETE'} at "
            f"t = {s['t_reached_s']:.4f} s; {len(s['combustion'])} sparks; mass residual "
            f"{_rust_e(s['mass_balance']['relative'])}, first-law residual "
            f"{_rust_e(s['energy_balance']['relative'])} (relative); {s['solver']['steps']} steps "
            f"in {s['wall_time_s']:.3f} s; outputs in {out}{plots}"
        )
    for w in s.get("warnings", []):
        sys.stderr.write(f"flpec: warning: {w}\n")
    if s.get("failure"):
        sys.stderr.write(
            f"flpec: error: the simulation stopped early: {s['failure']}; outputs in {out} "
            "are marked incomplete\n"
        )
        return 1
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "list":
            for name in _core.built_in_scenarios():
                print(f"{name:<16} {Scenario.load(name).description}")
            return 0
        return _run(args)
    except (ScenarioError, OSError) as e:
        sys.stderr.write(f"flpec: error: {e}\n")
        return 2
    except SimulationError as e:
        sys.stderr.write(f"flpec: error: {e}\n")
        return 1


if __name__ == "__main__":
    sys.exit(main())

"""The verdicts of ``recurrence verify``, exhaustive or ``--sampled``: the grid from the options, the
outputs checked before any work, the run on the results store, and the table, JSON or Markdown report."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path

from recurrence._paths import check_name, check_output
from recurrence._resources import usable_cpus
from recurrence.claims import Claim, loaded_sources
from recurrence.cli.options import UsageError, progress
from recurrence.cli.output import write_text
from recurrence.store import ResultStore, default_store_path, store_files
from recurrence.verify import MAX_STATES, Grid, SampledGrid, Verdicts, verify
from recurrence.verify.report import verdicts_markdown, verdicts_table
from recurrence.verify.witness_files import check_witness_folder

__all__ = ["check_outputs", "compute_verdicts", "emit_verdicts", "exhaustive_grid", "sampled_grid"]


def exhaustive_grid(args: argparse.Namespace) -> Grid:
    """The grid of the exhaustive sweep: ``--max-sites``, ``--min-sites``, ``--vmax``, ``--t-wait``,
    ``--max-states``, ``--rule``, with the defaults of ``--quick`` or of the full run."""
    max_sites = args.max_sites if args.max_sites is not None else (7 if args.quick else 12)
    max_states = args.max_states if args.max_states is not None else (30_000 if args.quick else MAX_STATES)
    return Grid(max_sites, args.min_sites or 1, args.vmax, args.t_wait, max_states, args.rule or "tollbooth")


def sampled_grid(args: argparse.Namespace) -> SampledGrid:
    """The grid of ``--sampled``: ``--sites``, ``--spacing``, ``--vmax``, ``--t-wait``, ``--samples``,
    ``--seed``, ``--density``, ``--max-steps``, ``--rule``."""
    return SampledGrid(args.sites or (100, 1000), args.spacing or (3, 5, 10), args.vmax, args.t_wait,
                       32 if args.samples is None else args.samples, args.seed or 0, args.density,
                       10**6 if args.max_steps is None else args.max_steps, args.rule or "tollbooth")


def _store_path(args: argparse.Namespace) -> Path:
    return Path(args.store) if args.store is not None else default_store_path()


def compute_verdicts(args: argparse.Namespace, claims: Sequence[Claim]) -> Verdicts:
    """Run the claims over the grid on the results store, after checking every output."""
    grid = sampled_grid(args) if args.sampled else exhaustive_grid(args)
    store = _store_path(args)
    check_name(store, "--store", "open")  # its directory is made when missing
    if args.report is not None:
        check_name(args.report, "--report", "write")
    check_outputs(store, args.report, args.claims_from)  # the store's and the claims' own words first
    if args.report is not None:
        check_output(args.report, "--report")
    if grid.mode == "sampled" and not args.from_store:
        check_witness_folder(store.parent / "witnesses")
    jobs = usable_cpus() if args.jobs is None else args.jobs
    with ResultStore(store, readonly=args.from_store) as opened:
        return verify(grid, claims, store=opened, jobs=jobs, scheduler=args.scheduler, max_memory=args.max_memory,
                      progress=progress(args), from_store=args.from_store, symmetry=not args.no_symmetry,
                      max_time=args.max_time)


def check_outputs(store: Path, report: str | None, inputs: Sequence[str]) -> None:
    """Refuse, before anything is computed or written, a report that would overwrite the store, a claims file
    or a module loaded (asked again before the report is written: a check may import a helper as it runs),
    and a store that is a claims file or a module loaded (an empty file would be taken for an empty store)."""
    code = next((p for p in loaded_sources(inputs) if _same_file(store, p)), None)
    if code is not None:
        raise UsageError(f"--store {store} would overwrite {code}, Python code beside a claims file or "
                         "loaded by this run")
    if report is None:
        return
    target = Path(report)
    if report == "" or target.is_dir():
        raise UsageError(f"--report needs a file name, got {report!r}")
    if any(_same_file(target, g) for g in store_files(store)):
        raise UsageError(f"--report {report} would overwrite the results store {store}")
    if any(_same_file(target, Path(i)) for i in inputs):
        raise UsageError(f"--report {report} would overwrite the claims file it reads")
    code = next((p for p in loaded_sources(inputs) if _same_file(target, p)), None)
    if code is not None:  # a helper module of a claims file, or any other code this run has loaded
        raise UsageError(f"--report {report} would overwrite {code}, Python code beside a claims file or "
                         "loaded by this run")
    if not target.resolve().parent.is_dir():
        raise UsageError(f"cannot write the report {report}: its directory does not exist")


def _same_file(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def emit_verdicts(args: argparse.Namespace, verdicts: Verdicts) -> int:
    """Write the report, print the table or JSON; the exit code is the verdicts' own."""
    if args.report:
        check_outputs(_store_path(args), args.report, args.claims_from)
        write_text(args.report, verdicts_markdown(verdicts))
    if args.json:
        print(verdicts.to_json())
    elif verdicts.mode == "sampled":
        print(verdicts_table(verdicts, witness_dir=None if args.from_store else _store_path(args).parent / "witnesses"))
    else:
        print(verdicts_table(verdicts))
    return verdicts.exit_code

"""Bad input, tried as a careless or hostile user would: one line naming the problem, never a traceback.

Every command-line case runs :func:`recurrence.cli.main` in a fresh directory and checks the exit
code, that stderr is exactly one line with the expected words, that stdout is empty and that no
file appeared or changed.  A full disk and Ctrl-C run in a subprocess.  The Python API cases check
that misuse raises ``TypeError`` or ``ValueError`` naming the argument.  Last, the memory guard is
checked against the process's own limits.
"""

from __future__ import annotations

import contextlib
import os
import resource
import signal
import subprocess
import sys
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path

import pytest

from recurrence import _resources, cli
from recurrence.cli import main
from recurrence.ensemble import batch_orbits, finite_size_scan, random_ensemble, states_ensemble, step_states
from recurrence.errors import ModelError
from recurrence.exploration import analyze_state_space, explore, state_graph, successor_table
from recurrence.indexing import StateIndex
from recurrence.model import Ring, State, format_state, parse_state
from recurrence.orbits import analyze_orbit, brent, floyd, spacetime_diagram
from recurrence.patterns import check_pattern, parse_pattern
from recurrence.rules import step
from recurrence.theorem import critical_densities, mean_speed, regime, regimes, ring_theorem_speed, theorem_case

RING = ["--sites", "12", "--booths", "2", "--vmax", "3", "--t-wait", "2"]
TINY = ["--sites", "4", "--booths", "1", "--vmax", "2", "--t-wait", "1"]
STATE = "[0]01110[1:1]00101"
ORBIT = ["orbit", *RING, "--state", STATE]
THEOREM = ["theorem", "--vmax", "3", "--t-wait", "1"]
STATES = ["states", *RING, "--cars", "6", "--quiet"]
PATTERN = ["pattern", *RING, "--pattern", "[1]01", "--cars", "3", "--quiet"]
ENSEMBLE = ["ensemble", *RING, "--cars", "6", "--samples", "2", "--quiet"]
FIG1 = ["plot", "fig1", "--sites", "10", "--sample-sites", "", "-o", "f.png"]
DIAGRAM = ["plot", "diagram", "--vmax", "3", "--t-wait", "1", "-o", "d.png"]
SPACETIME = ["plot", "spacetime", *TINY, "--state", "[1]100", "-o", "s.png"]
CASCADE = ["plot", "cascade", *TINY, "-o", "c.png"]
BASINS = ["plot", "basins", *TINY, "--cars", "2", "-o", "b.png"]
VERIFY = ["verify", "--quick", "--quiet", "--store", "s.db"]
SAMPLED = ["verify", "--sampled", "--quiet", "--store", "s.db"]
PROVE = ["prove", "--pattern", "[1]01", "--steps", "2", "--spacing", "4", "--vmax", "2", "--t-wait", "1"]
SCAN = ["scan", "--sites", "6", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--quiet"]
CONJECTURE = ["conjecture", "--spacing", "3", "--vmax", "2", "--t-wait", "1", "--max-sites", "6", "--no-held-out",
              "--quiet"]
RECURRENT = ["prove", "--recurrent", "--booths", "0", "--vmax", "1", "--rule", "fi", "--pattern", "1100"]
HUGE = "99999999999999999999"
LONG = "9" * 5000


def _with(argv: list[str], option: str, value: str) -> list[str]:
    """``argv`` with ``option`` set to ``value`` (replaced if present, else added)."""
    if option in argv:
        i = argv.index(option)
        return [*argv[:i + 1], value, *argv[i + 2:]]
    return [*argv, option, value]


CASES: list[tuple[str, list[str], str]] = [
    # integers out of any sensible range, for every integer option of every command
    ("orbit-sites-huge", _with(ORBIT, "--sites", HUGE), "sites must be at most 1000000"),
    ("orbit-sites-5000-digits", _with(ORBIT, "--sites", LONG), "sites must be at most 1000000"),
    ("orbit-sites-zero", _with(ORBIT, "--sites", "0"), "sites must be at least 1"),
    ("orbit-booths-huge", _with(ORBIT, "--booths", "1000000000000"), "booth count must be at most"),
    ("orbit-vmax-huge", _with(ORBIT, "--vmax", HUGE), "vmax must be at most 1000000"),
    ("orbit-t-wait-huge", _with(ORBIT, "--t-wait", HUGE), "t_wait must be at most 4611686018427387904"),
    ("orbit-booth-site-huge", ["orbit", "--sites", "4", "--booth-sites", "1000000", "--vmax", "2",
                               "--t-wait", "0", "--state", "0000"], "booth site must be at most 999999"),
    ("theorem-vmax-huge", [*THEOREM[:2], HUGE, *THEOREM[3:], "--booth-density", "1/10"], "vmax must be at most"),
    ("theorem-t-wait-huge", ["theorem", "--vmax", "3", "--t-wait", HUGE, "--booth-density", "1/10"],
     "t_wait must be at most 4611686018427387904"),
    ("theorem-sites-huge", [*THEOREM, "--sites", HUGE, "--booths", "1"], "sites must be at most"),
    ("theorem-booths-zero", [*THEOREM, "--sites", "10", "--booths", "0"], "booth count must be at least 1"),
    ("states-cars-huge", _with(STATES, "--cars", HUGE), "cars must be at most"),
    ("states-cars-negative", _with(STATES, "--cars", "-1"), "cars must be at least 0"),

    ("states-vmax-huge", _with(STATES, "--vmax", HUGE), "vmax must be at most"),
    ("pattern-cars-huge", _with(PATTERN, "--cars", HUGE), "cars must be at most"),
    ("ensemble-samples-huge", _with(ENSEMBLE, "--samples", HUGE), "samples must be at most"),
    ("ensemble-seed-negative", _with(ENSEMBLE, "--seed", "-1"), "seed must be at least 0"),
    ("ensemble-seed-huge", _with(ENSEMBLE, "--seed", str(2**64)), "seed must be at most"),
    ("ensemble-max-steps-huge", _with(ENSEMBLE, "--max-steps", HUGE), "max steps must be at most"),
    ("ensemble-witnesses-huge", _with(ENSEMBLE, "--witnesses", HUGE), "witnesses must be at most"),
    ("ensemble-cars-huge", _with(ENSEMBLE, "--cars", HUGE), "cars must be at most"),
    ("ensemble-scan-huge", [*ENSEMBLE, "--scan", "1000000000000"], "ring size must be at most 1000000"),
    ("ensemble-scan-too-many", [*ENSEMBLE, "--scan", ",".join(["12"] * 1001)], "at most 1000 values"),
    ("plot-dpi-huge", _with(FIG1, "--dpi", "100000"), "dpi must be at most"),
    ("plot-samples-huge", _with(FIG1, "--samples", HUGE), "samples must be at most"),
    ("plot-seed-negative", _with(FIG1, "--seed", "-1"), "seed must be at least 0"),
    ("plot-sites-huge", _with(FIG1, "--sites", HUGE), "ring size must be at most"),
    ("plot-diagram-vmax-huge", [*_with(DIAGRAM, "--vmax", HUGE), "--booth-density", "1/10"], "vmax must be at most"),
    ("plot-periods-huge", _with(SPACETIME, "--periods", HUGE), "periods must be at most"),
    ("plot-cascade-cars-huge", _with(CASCADE, "--cars", HUGE), "cars must be at most"),
    ("plot-basins-cars-huge", _with(BASINS, "--cars", HUGE), "cars must be at most"),
    ("plot-basins-part-huge", _with(BASINS, "--part", HUGE), "attractor index must be at most"),
    ("verify-vmax-range-huge", _with(VERIFY, "--vmax", "1-1000000000000"), "vmax must be at most"),
    ("verify-vmax-range-long", _with(VERIFY, "--vmax", "1-100000"), "at most 1000 values of vmax"),
    ("verify-t-wait-range-huge", _with(VERIFY, "--t-wait", f"0-{HUGE}"), "t_wait must be at most 4611686018427387904"),
    ("verify-max-sites-huge", _with(VERIFY, "--max-sites", HUGE), "max sites must be at most"),
    ("verify-min-sites-huge", _with(VERIFY, "--min-sites", HUGE), "min sites must be at most"),
    ("verify-max-states-huge", _with(VERIFY, "--max-states", LONG), "max states must be at most"),
    # --jobs: at most the processors this process may use
    ("states-jobs-10000", _with(STATES, "--jobs", "10000"), "--jobs must be at most"),
    ("states-jobs-zero", _with(STATES, "--jobs", "0"), "--jobs must be at least 1"),
    ("verify-jobs-10000", _with(VERIFY, "--jobs", "10000"), "--jobs must be at most"),
    # digits that are not ASCII, and other lenient integer syntax
    ("orbit-sites-arabic", _with(ORBIT, "--sites", "١٢"), "expected an integer, got '١٢'"),
    ("orbit-sites-underscore", _with(ORBIT, "--sites", "1_2"), "expected an integer"),
    ("theorem-vmax-arabic", ["theorem", "--vmax", "٣", "--t-wait", "1", "--booth-density", "1/10"],
     "expected an integer"),
    ("orbit-booth-sites-arabic", ["orbit", "--sites", "4", "--booth-sites", " ٣", "--vmax", "2", "--t-wait", "0",
                                  "--state", "000[0]"], "expected comma-separated integers"),
    ("orbit-state-arabic-wait", ["orbit", "--sites", "4", "--booth-sites", "0", "--vmax", "2", "--t-wait", "2",
                                 "--state", "[1:١]000"], "cannot read the state at character 1"),
    ("pattern-arabic-wait", _with(PATTERN, "--pattern", "[1:١]01"), "cannot read the pattern"),
    ("ensemble-seed-arabic", _with(ENSEMBLE, "--seed", "٣"), "expected an integer"),
    ("plot-part-superscript", _with(BASINS, "--part", "²"), "expected all, recurrent or an attractor index"),
    ("plot-part-arabic", _with(BASINS, "--part", "٣"), "expected all, recurrent or an attractor index"),
    ("verify-vmax-arabic", _with(VERIFY, "--vmax", "٣"), "expected integers like 1-4"),
    ("theorem-booth-density-arabic", [*THEOREM, "--booth-density", "١/١٠"], "booth density must be a fraction"),
    ("states-max-memory-arabic", [*STATES, "--max-memory", "١G"], "expected a size like 3G"),
    # empty items and empty values
    ("orbit-booth-sites-empty-item", ["orbit", "--sites", "4", "--booth-sites", "1,,3", "--vmax", "2",
                                      "--t-wait", "0", "--state", "0[1]0[0]"], "(an empty item)"),
    ("ensemble-scan-empty-item", [*ENSEMBLE, "--scan", "12,,24"], "(an empty item)"),
    ("ensemble-scan-empty", [*ENSEMBLE, "--scan", ""], "expected comma-separated integers"),
    ("plot-sites-empty-item", _with(FIG1, "--sites", "10,,20"), "(an empty item)"),
    ("plot-cascade-cars-empty-item", _with(CASCADE, "--cars", "1,,2"), "(an empty item)"),
    ("verify-vmax-empty-item", _with(VERIFY, "--vmax", "1,,3"), "expected integers like 1-4"),
    ("verify-vmax-empty-range", _with(VERIFY, "--vmax", "4-1"), "the range 4-1 is empty"),
    ("verify-store-empty", _with(VERIFY, "--store", ""), "argument --store: expected a file name"),
    ("verify-store-blank", _with(VERIFY, "--store", "  "), "argument --store: expected a file name"),
    ("ensemble-states-file-empty", [*ENSEMBLE[:-5], "--states-file", "", "--quiet"], "expected a file name"),
    # densities: not in (0, 1], zero, or with huge numerators and denominators
    ("theorem-booth-density-1e-5000", [*THEOREM, "--booth-density", "1e-5000"], "more than 18 digits"),
    ("theorem-booth-density-exponent", [*THEOREM, "--booth-density", "1e-999999999"], "more than 18 digits"),
    ("theorem-booth-density-long", [*THEOREM, "--booth-density", "1/" + LONG], "more than 18 digits"),
    ("theorem-booth-density-zero", [*THEOREM, "--booth-density", "0.0"], "booth density must be in (0, 1]"),
    ("theorem-booth-density-two", [*THEOREM, "--booth-density", "2"], "booth density must be in (0, 1]"),
    ("theorem-booth-density-inf", [*THEOREM, "--booth-density", "inf"], "booth density must be a fraction"),
    ("theorem-booth-density-1/0", [*THEOREM, "--booth-density", "1/0"], "booth density must be a fraction"),
    ("theorem-density-1e-5000", [*THEOREM, "--booth-density", "1/10", "--density", "1e-5000"],
     "more than 18 digits"),
    ("theorem-density-nan", [*THEOREM, "--booth-density", "1/10", "--density", "nan"], "density must be a fraction"),
    ("ensemble-density-1e-5000", [*ENSEMBLE[:-5], "--density", "1e-5000", "--quiet"], "more than 18 digits"),
    ("ensemble-density-zero", [*ENSEMBLE[:-5], "--density", "0", "--quiet"], "density must be in (0, 1]"),
    ("plot-diagram-booth-density-1e-5000", [*DIAGRAM, "--booth-density", "1e-5000"], "more than 18 digits"),
    ("plot-diagram-booth-density-zero", [*DIAGRAM, "--booth-density", "0"], "booth density must be in (0, 1]"),
    ("plot-diagram-booth-density-two", [*DIAGRAM, "--booth-density", "2"], "booth density must be in (0, 1]"),
    ("plot-diagram-rule-unknown", [*DIAGRAM, "--booth-density", "1/10", "--rule", "nagel"],
     "unknown rule 'nagel' (known: fi, tollbooth)"),
    # --max-memory
    ("states-max-memory-inf", [*STATES, "--max-memory", "infG"], "expected a size like 3G"),
    ("states-max-memory-1e400", [*STATES, "--max-memory", "1e400G"], "expected a size like 3G"),
    ("states-max-memory-nan", [*STATES, "--max-memory", "nanG"], "expected a size like 3G"),
    ("states-max-memory-zero", [*STATES, "--max-memory", "0"], "the size must be above 0"),
    ("states-max-memory-absurd", [*STATES, "--max-memory", "999999T"], "at most 1024T"),
    ("pattern-max-memory-inf", [*PATTERN, "--max-memory", "infG"], "expected a size like 3G"),
    ("ensemble-max-memory-inf", [*ENSEMBLE, "--max-memory", "1e400G"], "expected a size like 3G"),
    ("verify-max-memory-inf", [*VERIFY, "--max-memory", "infG"], "expected a size like 3G"),
    # waits that the ring cannot have
    ("pattern-wait-above-t-wait", _with(PATTERN, "--pattern", "[1:5]01"), "asks for wait 5 at position 1"),
    ("pattern-waiting-with-t-wait-0", ["pattern", "--sites", "6", "--booths", "1", "--vmax", "2", "--t-wait", "0",
                                       "--pattern", "[1:+]", "--quiet"], "asks for a waiting car"),
    ("pattern-wait-huge", _with(PATTERN, "--pattern", f"[1:{HUGE}]01"), "larger than any t_wait"),
    ("orbit-state-wait-5000-digits", _with(ORBIT, "--state", f"[1:{LONG}]01110[1:1]00101"),
     "is larger than t_wait = 2"),
    # files
    ("ensemble-states-file-binary", [*ENSEMBLE[:-5], "--states-file", "binary.bin"], "not UTF-8 text"),
    ("ensemble-states-file-directory", [*ENSEMBLE[:-5], "--states-file", "."], "cannot read ."),
    # a figure of too many pixels
    ("plot-pixels", _with(SPACETIME, "--dpi", "10000"), "pixels, more than 100,000,000"),
    # scan
    ("scan-sites-zero", _with(SCAN, "--sites", "0"), "sites must be at least 1"),
    ("scan-sites-empty-item", _with(SCAN, "--sites", "6,,8"), "expected integers like 1-4"),
    ("scan-booths-negative", _with(SCAN, "--booths", "-1"), "booth count must be at least 0"),
    ("scan-rule-unknown", _with(SCAN, "--rule", "tollbooth,nagel"), "unknown rule 'nagel' (known: fi, tollbooth)"),
    ("scan-rule-twice", _with(SCAN, "--rule", "fi,fi"), "a rule is given more than once"),
    ("orbit-rule-unknown", [*ORBIT, "--rule", "nagel"], "unknown rule 'nagel'"),
    ("orbit-waits-count", ["orbit", "--sites", "6", "--booth-sites", "0,3", "--vmax", "2", "--t-wait", "1,2,3",
                           "--state", "[0]00[0]00"], "t_wait gives 3 waits for 2 booths"),
    ("orbit-wait-above-own-booth", ["orbit", "--sites", "6", "--booth-sites", "0,3", "--vmax", "2", "--t-wait",
                                    "2,0", "--state", "[0]00[1:1]00"], "wait 1 is larger than t_wait = 0 of its booth"),
    ("verify-rule-unknown", [*VERIFY, "--rule", "nagel"], "unknown rule 'nagel'"),
    ("orbit-t-wait-missing", ["orbit", "--sites", "6", "--booths", "2", "--vmax", "2", "--state", "[0]00[0]00"],
     "required for a ring with booths: --t-wait"),
    ("plot-width-unitless", _with(SPACETIME, "--width", "7"), "a width needs a unit"),
    ("plot-width-too-narrow", _with(SPACETIME, "--width", "1in"), "between 2 and 30 inches"),
    ("plot-preset-unknown", _with(SPACETIME, "--preset", "a4"), "or one-column or two-column; got 'a4'"),
    ("plot-width-and-preset", [*SPACETIME, "--width", "7in", "--preset", "one-column"], "not allowed with argument"),
    ("scan-booths-not-dividing", _with(SCAN, "--booths", "4"), "does not divide"),
    ("scan-vmax-zero", _with(SCAN, "--vmax", "0"), "vmax must be at least 1"),
    ("scan-t-wait-negative", _with(SCAN, "--t-wait", "-1"), "t_wait must be at least 0, got -1"),
    ("scan-cars-empty-item", _with(SCAN, "--cars", "1,,2"), "expected integers like 1-4"),
    ("scan-csv-empty", _with(SCAN, "--csv", ""), "argument --csv: expected a file name"),
    ("scan-max-memory-inf", _with(SCAN, "--max-memory", "infG"), "expected a size like 3G"),
    ("scan-too-large", _with(SCAN, "--max-memory", "1K"), "the scan's largest sector S(6, 4)"),
    # verify: claims files, and the sampled sweep's options
    ("verify-claims-from-missing", _with(VERIFY, "--claims-from", "nothere.py"), "cannot read the claims file"),
    ("verify-list-claims-missing", [*VERIFY, "--list-claims", "--claims-from", "nothere.py"],
     "cannot read the claims file"),
    ("verify-samples-without-sampled", _with(VERIFY, "--samples", "3"),
     "--samples does not apply to the exhaustive sweep; it is for --sampled"),
    ("verify-sampled-max-sites", [*SAMPLED, "--max-sites", "5"], "--max-sites does not apply to --sampled"),
    ("verify-sampled-samples-zero", [*SAMPLED, "--samples", "0"], "samples must be at least 1"),
    ("verify-sampled-seed-negative", [*SAMPLED, "--seed", "-1"], "seed must be at least 0"),
    ("verify-sampled-spacing-zero", [*SAMPLED, "--spacing", "0"], "spacing must be at least 1"),
    ("verify-sampled-density-two", [*SAMPLED, "--density", "2"], "density must be in (0, 1], got 2"),
    ("verify-sampled-max-steps-zero", [*SAMPLED, "--max-steps", "0"], "max steps must be at least 1"),
    # orbit: a state file and the step limit
    ("orbit-state-file-missing", [*ORBIT[:-2], "--state-file", "nothere.txt"], "cannot read nothere.txt"),
    ("orbit-max-steps-zero", [*ORBIT, "--max-steps", "0"], "max steps must be at least 1, got 0"),
    # file names the file system refuses, and directories that are not there: refused before any work
    ("verify-store-300-characters", _with(VERIFY, "--store", "s" * 300), "a part of a file name has at most"),
    ("verify-report-300-characters", [*VERIFY, "--report", "r" * 300 + ".md"], "a part of a file name has at most"),
    ("verify-report-path-too-long", [*VERIFY, "--report", "/".join(["d" * 200] * 30)],
     "a file name has fewer than"),
    ("scan-csv-300-characters", _with(SCAN, "--csv", "c" * 300), "a part of a file name has at most"),
    ("scan-csv-missing-directory", _with(SCAN, "--csv", "missing/t.csv"), "its directory does not exist"),
    ("scan-csv-a-directory", _with(SCAN, "--csv", "."), "it is a directory"),
    ("plot-output-300-characters", _with(FIG1, "-o", "p" * 300 + ".png"), "a part of a file name has at most"),
    ("plot-output-missing-directory", _with(FIG1, "-o", "missing/x.png"), "its directory does not exist"),
    ("plot-output-under-a-file", _with(CASCADE, "-o", "binary.bin/c.png"), "binary.bin is not a directory"),
    # scan: car counts no ring has, and two tables on one standard output
    ("scan-cars-above-sites", _with(SCAN, "--cars", "7"), "cars 7 is more than the 6 sites of the ring"),
    ("scan-cars-above-every-ring", [*_with(SCAN, "--sites", "4,6"), "--cars", "2,9"],
     "cars 9 is more than the 6 sites of the largest ring"),
    ("scan-csv-stdout-and-json", [*SCAN, "--csv", "-", "--json"], "--csv - and --json both write to standard output"),
    # verify: an empty claim name
    ("verify-claims-empty-item", [*VERIFY, "--claims", "theorem1,,prop1"], "(an empty item)"),
    ("verify-claims-empty", [*VERIFY, "--claims", ""], "(an empty item)"),
    # --max-time: its syntax, and runs estimated above it (refused before any work)
    ("states-max-time-zero", [*STATES, "--max-time", "0"], "the duration must be above 0"),
    ("states-max-time-word", [*STATES, "--max-time", "soon"], "expected a duration like 90s"),
    ("states-max-time-huge", [*STATES, "--max-time", "999999999999d"], "at most 1,000,000,000 s"),
    ("states-over-max-time", ["states", "--sites", "24", "--booth-sites", "0,7", "--vmax", "3", "--t-wait", "1",
                              "--cars", "12", "--max-time", "1", "--quiet"],
     "S(24, 12) of 6,054,958 states: about 13 s at 500,000 states a second; the limit is 1 s "
     "(raise it with --max-time)"),
    ("pattern-over-the-default-time", ["pattern", "--sites", "9", "--booths", "3", "--vmax", "1000000", "--t-wait",
                                       "300", "--pattern", "[1]01", "--max-memory", "1024T", "--quiet"],
     "the limit is 30 min (raise it with --max-time)"),
    ("scan-over-max-time", [*_with(SCAN, "--sites", "20"), "--max-time", "1s"], "the limit is 1 s"),
    ("ensemble-over-max-time", ["ensemble", "--sites", "1000000", "--booths", "100000", "--vmax", "2", "--t-wait",
                                "1", "--density", "1/2", "--samples", "4", "--max-time", "60", "--quiet"],
     "4 rows of 500,000 cars for up to 2,000 steps: at most about 3 min 20 s at 20,000,000 car-steps a second"),
    ("ensemble-scan-over-max-time", [*ENSEMBLE, "--scan", "1200,2400", "--max-steps", "100000", "--max-time", "10"],
     "2 rows of 1,800 cars for up to 100,000 steps: at most about 18 s"),
    ("orbit-over-max-time", [*ORBIT, "--max-steps", "10000000000"], "the limit is 30 min (raise it with --max-time)"),
    ("verify-sampled-max-time", [*SAMPLED, "--max-time", "1h"],
     "--max-time does not apply to --sampled; it is for the exhaustive sweep"),
    # conjecture: families not well defined, runs beyond memory, outputs that cannot be written
    ("conjecture-booths-nonzero", ["conjecture", "--booths", "2", "--vmax", "2"], "booth count must be at most 0"),
    ("conjecture-spacing-and-booths", [*CONJECTURE, "--booths", "0"], "not allowed with argument"),
    ("conjecture-no-t-wait", ["conjecture", "--spacing", "3", "--vmax", "2"], "required with --spacing: --t-wait"),
    ("conjecture-waits-without-booths", ["conjecture", "--booths", "0", "--vmax", "2", "--t-wait", "1,2"],
     "per-booth waits are not defined"),
    ("conjecture-max-sites-no-ring", _with(CONJECTURE, "--max-sites", "2"), "--max-sites 2 holds no ring"),
    ("conjecture-max-sites-alternating", [*_with(CONJECTURE, "--t-wait", "1,2"), "--max-sites", "5"],
     "--max-sites 5 holds no ring"),
    ("conjecture-beyond-memory", [*CONJECTURE, "--max-memory", "1M"], "needs about"),
    ("conjecture-beyond-indexing", _with(CONJECTURE, "--max-sites", "90"), "beyond what the exhaustive engine"),
    ("conjecture-plot-format", [*CONJECTURE, "--plot", "out.txt"], "cannot tell the format of 'out.txt'"),
    ("conjecture-plot-directory", [*CONJECTURE, "--plot", "nodir/out.png"], "its directory does not exist"),
    ("conjecture-samples-zero", [*CONJECTURE, "--samples", "0"], "samples must be at least 1"),
    ("conjecture-rule-unknown", [*CONJECTURE, "--rule", "nagel"], "unknown rule 'nagel'"),
    ("conjecture-vmax-zero", _with(CONJECTURE, "--vmax", "0"), "vmax must be at least 1"),
    # prove: patterns, the question and the family
    ("prove-pattern-invalid", _with(PROVE, "--pattern", "1x"), "cannot read the pattern at character 2"),
    ("prove-pattern-empty", _with(PROVE, "--pattern", ""), "the pattern is empty"),
    ("prove-pattern-missing", ["prove", *PROVE[3:]], "give at least one --pattern"),
    ("prove-booth-off-phase", _with(PROVE, "--pattern", "[1]0[1]"), "are not whole blocks apart (spacing 4)"),
    ("prove-booth-without-booths", ["prove", "--pattern", "[1]0", "--steps", "1", "--booths", "0", "--vmax", "2"],
     "has a booth token but the rings have no booths"),
    ("prove-wait-too-large", _with(PROVE, "--pattern", "[1:3]"), "but t_wait = 1: it can never match"),
    ("prove-steps-zero", _with(PROVE, "--steps", "0"), "steps must be at least 1"),
    ("prove-steps-huge", _with(PROVE, "--steps", HUGE), "steps must be at most 16"),
    ("prove-no-question", [*PROVE[:3], *PROVE[5:]],
     "one of the arguments --steps --recurrent --check-certificate is required"),
    ("prove-booths-nonzero", ["prove", "--pattern", "1", "--steps", "1", "--booths", "2", "--vmax", "2"],
     "prove takes --booths 0 (no booths) only"),
    ("prove-spacing-zero", _with(PROVE, "--spacing", "0"), "spacing must be at least 1"),
    ("prove-spacing-and-booths", [*PROVE, "--booths", "0"], "not allowed with argument --spacing"),
    ("prove-spacing-without-t-wait", PROVE[:-2],
     "required for a family with booths: --t-wait"),
    ("prove-vmax-huge", _with(PROVE, "--vmax", HUGE), "vmax must be at most 64"),
    ("prove-graph-too-large", [*PROVE, "--max-nodes", "100"], "the graph needs more than"),
    # prove --recurrent and --check-certificate
    ("prove-density-two", [*RECURRENT, "--density", "<=2"], "with 0 < p/q <= 1"),
    ("prove-density-zero", [*RECURRENT, "--density", ">=0"], "with 0 < p/q <= 1"),
    ("prove-density-no-comparison", [*RECURRENT, "--density", "1/2"], "must be <=p/q or >=p/q"),
    ("prove-density-decimal", [*RECURRENT, "--density", "<=0.5"], "must be <=p/q or >=p/q"),
    ("prove-density-huge", [*RECURRENT, "--density", "<=1/" + LONG], "must be <=p/q or >=p/q"),
    ("prove-density-without-recurrent", ["prove", "--steps", "1", *RECURRENT[2:], "--density", "<=1/2"],
     "--density needs --recurrent"),
    ("prove-certificate-without-recurrent", ["prove", "--steps", "1", *RECURRENT[2:], "--certificate", "c.json"],
     "--certificate needs --recurrent"),
    ("prove-max-window-huge", [*RECURRENT, "--max-window", HUGE], "max window must be at most 12"),
    ("prove-max-window-zero", [*RECURRENT, "--max-window", "0"], "max window must be at least 1"),
    ("prove-window-refused", ["prove", "--recurrent", "--spacing", "2", "--vmax", "3", "--t-wait", "2",
                              "--pattern", "11", "--max-window", "12", "--certificate", "c.json"],
     "needs up to 42,467,328 edges"),
    ("prove-recurrent-no-pattern", RECURRENT[:-2], "give at least one --pattern"),
    ("prove-recurrent-no-family", [*RECURRENT[:2], *RECURRENT[4:]], "one of the arguments --spacing --booths"),
    ("prove-recurrent-no-vmax", [*RECURRENT[:4], *RECURRENT[6:]], "the following arguments are required: --vmax"),
    ("prove-recurrent-tilde-on-booths", ["prove", "--recurrent", "--spacing", "1", "--vmax", "2", "--t-wait", "0",
                                         "--pattern", "~01"], "matches no site of these rings"),
    ("prove-recurrent-booth-without-booths", _with(RECURRENT, "--pattern", "[1]0"), "has a booth token"),
    ("prove-wait-above-t-wait", ["prove", "--recurrent", "--spacing", "2", "--vmax", "2", "--t-wait", "1",
                                 "--pattern", "[1:2]0"], "asks for wait 2"),
    ("prove-certificate-no-directory", [*RECURRENT, "--certificate", "no/such/c.json"], "no such directory"),
    ("prove-certificate-is-a-directory", [*RECURRENT, "--certificate", "."], "it is a directory"),
    ("prove-check-missing", ["prove", "--check-certificate", "nothere.json"], "cannot read the certificate"),
    ("prove-check-binary", ["prove", "--check-certificate", "binary.bin"], "cannot read the certificate"),
    ("prove-check-with-family", ["prove", "--check-certificate", "c.json", "--vmax", "2"], "drop --vmax"),
    ("verify-all-sizes-sampled", ["verify", "--all-sizes", "--sampled", "--vmax", "2", "--t-wait", "0"],
     "argument --sampled: not allowed with argument --all-sizes"),
    # one option, one bound and one wording in every command; options refused in the modes they do not apply to
    ("verify-t-wait-negative", _with(VERIFY, "--t-wait", "-1"), "t_wait must be at least 0, got -1"),
    ("verify-min-sites-zero", _with(VERIFY, "--min-sites", "0"), "min sites must be at least 1, got 0"),
    ("verify-sampled-seed-huge", [*SAMPLED, "--seed", str(2**64)], "seed must be at most 18446744073709551615"),
    ("conjecture-seed-negative", [*CONJECTURE, "--seed", "-1"], "seed must be at least 0, got -1"),
    ("ensemble-witnesses-negative", _with(ENSEMBLE, "--witnesses", "-1"), "witnesses must be at least 0, got -1"),
    ("theorem-two-waits", [*THEOREM[:4], "1,2", "--booth-density", "1/10"],
     "expected one t_wait (every booth waits the same), got 2"),
    ("prove-t-wait-above-family", _with(PROVE, "--t-wait", "65"), "t_wait must be at most 64, got 65"),
    ("verify-sampled-no-symmetry", [*SAMPLED, "--no-symmetry"],
     "--no-symmetry does not apply to --sampled; it is for the exhaustive sweep"),
    ("verify-sampled-quick", ["verify", "--sampled", "--quick", "--store", "s.db"],
     "--quick does not apply to --sampled; it is for the exhaustive sweep"),
    ("verify-exhaustive-seed", [*VERIFY, "--seed", "3"], "--seed does not apply to the exhaustive sweep"),
    ("verify-all-sizes-rule", ["verify", "--all-sizes", "--rule", "fi", "--vmax", "2", "--t-wait", "0"],
     "--rule does not apply to --all-sizes"),
    ("verify-all-sizes-report", ["verify", "--all-sizes", "--report", "r.md", "--vmax", "2", "--t-wait", "0"],
     "--report does not apply to --all-sizes"),
    ("verify-all-sizes-store", ["verify", "--all-sizes", "--store", "s.db", "--vmax", "2", "--t-wait", "0"],
     "--store does not apply to --all-sizes"),
    ("verify-prune-vmax", ["verify", "--prune", "--store", "s.db", "--vmax", "2"], "--vmax does not apply to --prune"),
    ("verify-prune-and-sampled", ["verify", "--prune", "--sampled", "--store", "s.db"], "not allowed with argument"),
    ("scan-csv-stdout-and-compare", [*SCAN, "--csv", "-", "--compare"],
     "--csv - and --compare both write to standard output"),
    ("scan-compare-and-json", [*SCAN, "--compare", "--json"], "--compare and --json both write to standard output"),
    ("verify-all-sizes-no-claim-applies", ["verify", "--all-sizes", "--vmax", "1", "--t-wait", "0",
                                           "--spacing", "2", "--claims", "lemma3"], "no claim stated as patterns"),
]


def _snapshot(root: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*")}


@pytest.mark.parametrize(("argv", "message"), [pytest.param(a, m, id=i) for i, a, m in CASES])
def test_bad_input_is_one_line_exit_2(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "binary.bin").write_bytes(b"\x00\xff\xfe\x80 not text")
    before = _snapshot(tmp_path)
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert message in err, err
    assert "Traceback" not in err
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize(("argv", "work", "message"), [
    pytest.param(_with(FIG1, "-o", "missing/x.png"), "recurrence.plots.figure1", "its directory does not exist",
                 id="plot-fig1"),
    pytest.param(_with(CASCADE, "-o", "p" * 300 + ".png"), "recurrence.plots.image_cascade",
                 "a part of a file name", id="plot-cascade"),
    pytest.param(_with(SCAN, "--csv", "missing/t.csv"), "recurrence.tables.scan", "its directory does not exist",
                 id="scan-csv"),
    pytest.param([*VERIFY, "--report", "missing/r.md"], "recurrence.verify.verify", "its directory does not exist",
                 id="verify-report"),
    pytest.param(_with(VERIFY, "--store", "s" * 300), "recurrence.verify.verify", "a part of a file name",
                 id="verify-store"),
])
def test_an_output_that_cannot_be_written_is_refused_before_any_work(
    argv: list[str], work: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(work, lambda *a, **k: pytest.fail(f"{work} ran before the output was checked"))
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and message in err
    assert not any(tmp_path.iterdir())


def test_case_ids_are_distinct() -> None:
    ids = [i for i, _, _ in CASES]
    assert len(set(ids)) == len(ids)


def test_the_jobs_cap_admits_every_usable_processor(capsys: pytest.CaptureFixture[str]) -> None:
    cpus = str(_resources.usable_cpus())
    assert main(["states", *TINY, "--cars", "2", "--jobs", cpus, "--quiet", "--json"]) == 0
    assert main(["states", *TINY, "--cars", "2", "--jobs", str(int(cpus) + 1), "--quiet"]) == 2
    assert f"(this process may use {cpus} processors)" in capsys.readouterr().err


def test_an_empty_booth_list_is_a_ring_without_booths(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["orbit", "--sites", "4", "--booth-sites", "", "--vmax", "2", "--t-wait", "0", "--state", "1010"]
    assert main(argv) == 0
    assert "booths at []" in capsys.readouterr().out


# --- a full disk and Ctrl-C, in a subprocess --------------------------------------------------------


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("argv", [
    ["theorem", "--vmax", "2", "--t-wait", "0", "--booth-density", "1/10"],  # flushed only at exit
    ["states", *RING, "--cars", "6", "--json", "--quiet"],  # more than a buffer: fails while printing
])
def test_full_disk_is_one_line_exit_2(argv: list[str], tmp_path: Path) -> None:
    with open("/dev/full", "w") as full:
        run = subprocess.run([sys.executable, "-m", "recurrence", *argv], stdout=full, stderr=subprocess.PIPE,
                             text=True, cwd=tmp_path, check=False)
    assert run.returncode == 2
    assert run.stderr == f"recurrence {argv[0]}: error: cannot write the output: No space left on device\n"
    assert not any(tmp_path.iterdir())


_INTERRUPT = """
import os, signal, sys
import recurrence.exploration.classes as q
import recurrence.exploration.whole as ss
from recurrence.cli import main
def interrupting(real):
    def chunk(start):
        if start == 0:  # Ctrl-C: SIGINT to the whole process group, workers included
            os.killpg(0, signal.SIGINT)
        return real(start)
    return chunk
ss._chunk, q._chunk = interrupting(ss._chunk), interrupting(q._chunk)  # the whole space, rotation classes
sys.exit(main(["states", "--sites", "20", "--booths", "2", "--vmax", "3", "--t-wait", "1", "--cars", "10",
               "--quiet", "--jobs", sys.argv[1]]))
"""


@pytest.mark.parametrize("jobs", ["1", str(min(2, _resources.usable_cpus()))])
def test_ctrl_c_is_one_line_exit_130(jobs: str, tmp_path: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-c", _INTERRUPT, jobs], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=300)  # a worker killed by Ctrl-C can leave the pool waiting forever
    finally:
        with contextlib.suppress(ProcessLookupError):  # whatever is left of its process group
            os.killpg(proc.pid, signal.SIGKILL)
    assert (proc.returncode, out, err) == (130, "", "recurrence states: interrupted\n")


def test_ctrl_c_while_parsing_is_one_line_exit_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def interrupted() -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["theorem"]) == 130
    assert capsys.readouterr() == ("", "recurrence: interrupted\n")


# --- Python API misuse: TypeError or ValueError naming the argument --------------------------------

R = Ring.uniform(12, 2, vmax=3, t_wait=2)
S = parse_state(R, STATE)
F = Fraction
SMALL = Ring.uniform(4, 1, vmax=2, t_wait=1)

API: list[tuple[str, Callable[[], object], type[Exception], str]] = [
    ("analyze_orbit-state-none", lambda: analyze_orbit(R, None), TypeError, "state must be a State"),  # type: ignore[arg-type]
    ("analyze_orbit-ring-none", lambda: analyze_orbit(None, S), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("analyze_orbit-method-list", lambda: analyze_orbit(R, S, []), ValueError, "cycle-detection method"),  # type: ignore[arg-type]
    ("parse_state-int", lambda: parse_state(R, 123), TypeError, "text must be a str"),  # type: ignore[arg-type]
    ("parse_state-bytes", lambda: parse_state(R, b"0"), TypeError, "text must be a str"),  # type: ignore[arg-type]
    ("parse_state-ring-none", lambda: parse_state(None, "0"), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("from_cars-out-of-range", lambda: State.from_cars(4, [9]), ValueError, "car site must be at most 3"),
    ("from_cars-negative", lambda: State.from_cars(4, [-1]), ValueError, "car site must be at least 0"),
    ("from_cars-twice", lambda: State.from_cars(4, [1, 1]), ValueError, "car site 1 is given more than once"),
    ("from_cars-float-site", lambda: State.from_cars(4, [1.0]), TypeError, "car site must be an integer"),  # type: ignore[list-item]
    ("from_cars-float-sites", lambda: State.from_cars(4.0, [1]), TypeError, "sites must be an integer"),  # type: ignore[arg-type]
    ("from_cars-none", lambda: State.from_cars(4, None), TypeError, "cars must be an iterable"),  # type: ignore[arg-type]
    ("from_cars-wait-without-car", lambda: State.from_cars(4, [1], {2: 1}), ValueError, "waits gives site 2"),
    ("from_cars-negative-wait", lambda: State.from_cars(4, [1], {1: -3}), ValueError, "the wait at site 1"),
    ("from_cars-waits-list", lambda: State.from_cars(4, [1], [1]), TypeError, "waits must be a mapping"),  # type: ignore[arg-type]
    ("state-str-cell", lambda: State((1, "a")), TypeError, "cells must hold ints"),  # type: ignore[arg-type]
    ("state-list", lambda: State([0, -1]), TypeError, "cells must be a tuple"),  # type: ignore[arg-type]
    ("state-below-empty", lambda: State((-5,)), ValueError, "a cell is -1 (empty) or a wait"),
    ("ring-float-sites", lambda: Ring(12.0, (0,), 3, 2), TypeError, "sites must be an integer"),  # type: ignore[arg-type]
    ("ring-float-booth", lambda: Ring(12, (0.0,), 3, 2), TypeError, "booth site 0.0 is not"),  # type: ignore[arg-type]
    ("ring-float-vmax", lambda: Ring(12, (0,), 3.0, 2), TypeError, "vmax must be an integer"),  # type: ignore[arg-type]
    ("ring-booths-none", lambda: Ring(12, None, 3, 2), TypeError, "booths must be a sequence"),  # type: ignore[arg-type]
    ("ring-booths-str", lambda: Ring(12, "05", 3, 2), TypeError, "booths must be a sequence"),  # type: ignore[arg-type]
    ("ring-sites-huge", lambda: Ring(10**30, (0,), 3, 2), ValueError, "sites must be at most"),
    ("ring-t-wait-huge", lambda: Ring(12, (0,), 3, 2**62 + 1), ValueError,
     "t_wait must be at most 4611686018427387904"),
    ("uniform-float-count", lambda: Ring.uniform(12, 2.0, 3, 2), TypeError, "booth count must be an integer"),  # type: ignore[arg-type]
    ("mean_speed-float-density", lambda: mean_speed(0.5, 3, 2, F(1, 10)), TypeError, "density must be a Fraction"),  # type: ignore[arg-type]
    ("mean_speed-str-density", lambda: mean_speed("1/2", 3, 2, F(1, 10)), TypeError, "density must be a Fraction"),  # type: ignore[arg-type]
    ("mean_speed-float-booth-density", lambda: mean_speed(F(1, 2), 3, 2, 0.1), TypeError, "booth density"),  # type: ignore[arg-type]
    ("mean_speed-none", lambda: mean_speed(None, 3, 2, F(1, 10)), TypeError, "density must be"),  # type: ignore[arg-type]
    ("regime-float-density", lambda: regime(0.5, 3, 2, F(1, 10)), TypeError, "density must be a Fraction"),  # type: ignore[arg-type]
    ("regime-nan", lambda: regime(float("nan"), 3, 2, F(1, 10)), TypeError, "density must be a Fraction"),  # type: ignore[arg-type]
    ("regimes-float", lambda: regimes(3, 2, 0.1), TypeError, "booth density must be a Fraction"),  # type: ignore[arg-type]
    ("theorem_case-str", lambda: theorem_case(3, 2, "x"), TypeError, "booth density must be a Fraction"),  # type: ignore[arg-type]
    ("critical_densities-none", lambda: critical_densities(3, 2, None), TypeError, "booth density"),  # type: ignore[arg-type]
    ("ring_theorem_speed-float", lambda: ring_theorem_speed(R, 6.0), TypeError, "cars must be an integer"),  # type: ignore[arg-type]
    ("ring_theorem_speed-too-many", lambda: ring_theorem_speed(R, 99), ValueError, "cars must be at most 12"),
    ("ring_theorem_speed-ring-none", lambda: ring_theorem_speed(None, 3), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("step-str", lambda: step(R, "101"), TypeError, "state must be a State"),  # type: ignore[arg-type]
    ("step-ring-none", lambda: step(None, S), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("format_state-none", lambda: format_state(R, None), TypeError, "state must be a State"),  # type: ignore[arg-type]
    ("format_state-wrong-size", lambda: format_state(R, State((0,) * 3)), ValueError, "the state has 3 sites"),
    ("format_state-wrong-wait", lambda: format_state(R, State((5,) + (-1,) * 11)), ValueError, "wait 5"),
    ("StateIndex-float-cars", lambda: StateIndex(R, 2.0), ValueError, "cars must be an integer"),  # type: ignore[arg-type]
    ("StateIndex-ring-none", lambda: StateIndex(None, 2), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("analyze_state_space-str-cars", lambda: analyze_state_space(R, "3"), ValueError, "cars must be an integer"),  # type: ignore[arg-type]
    ("analyze_state_space-ring-none", lambda: analyze_state_space(None, 3), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("analyze_state_space-jobs-str", lambda: analyze_state_space(R, 3, jobs="2"), TypeError, "jobs must be"),  # type: ignore[arg-type]
    ("analyze_state_space-jobs-zero", lambda: analyze_state_space(R, 3, jobs=0), ValueError, "jobs must be"),
    ("analyze_state_space-memory-str", lambda: analyze_state_space(R, 3, max_memory="1G"), TypeError,  # type: ignore[arg-type]
     "max_memory must be"),
    ("explore-memory-negative", lambda: explore(R, 3, max_memory=-1), ValueError, "max_memory must be at least 1"),
    ("successor_table-jobs-none", lambda: successor_table(R, 3, jobs=None), TypeError, "jobs must be"),  # type: ignore[arg-type]
    ("state_graph-part", lambda: state_graph(SMALL, 2, part="x"), ValueError, "part must be"),
    ("random_ensemble-str-cars", lambda: random_ensemble(R, "6", 2), ValueError, "cars must be an integer"),  # type: ignore[arg-type]
    ("random_ensemble-zero-samples", lambda: random_ensemble(R, 6, 0), ValueError, "samples must be at least 1"),
    ("random_ensemble-float-samples", lambda: random_ensemble(R, 6, 2.0), ValueError, "samples must be"),  # type: ignore[arg-type]
    ("random_ensemble-too-many-cars", lambda: random_ensemble(R, 99, 2), ValueError, "cars must be between"),
    ("random_ensemble-negative-seed", lambda: random_ensemble(R, 6, 2, seed=-1), ValueError, "seed must be at least"),
    ("random_ensemble-str-seed", lambda: random_ensemble(R, 6, 2, seed="a"), TypeError, "seed must be an integer"),  # type: ignore[arg-type]
    ("random_ensemble-ring-none", lambda: random_ensemble(None, 6, 2), TypeError, "ring must be a Ring"),  # type: ignore[arg-type]
    ("states_ensemble-none-state", lambda: states_ensemble(R, [None]), TypeError, "state 0 is not a State"),  # type: ignore[list-item]
    ("states_ensemble-str", lambda: states_ensemble(R, "abc"), TypeError, "states must be a sequence"),  # type: ignore[arg-type]
    ("step_states-none", lambda: step_states(R, None), TypeError, "states must be a sequence"),  # type: ignore[arg-type]
    ("batch_orbits-none-state", lambda: batch_orbits(R, [None]), TypeError, "state 0 is not a State"),  # type: ignore[list-item]
    ("finite_size_scan-none", lambda: finite_size_scan(None, spacing=10, vmax=2, t_wait=1, density=F(1, 5),  # type: ignore[arg-type]
                                                       samples=2), TypeError, "sizes must be an iterable"),
    ("finite_size_scan-float-density", lambda: finite_size_scan([20], spacing=10, vmax=2, t_wait=1, density=0.2,  # type: ignore[arg-type]
                                                                samples=2), TypeError, "density must be a Fraction"),
    ("spacetime_diagram-none", lambda: spacetime_diagram(None), TypeError, "orbit must be an Orbit"),  # type: ignore[arg-type]
    ("spacetime_diagram-negative", lambda: spacetime_diagram(analyze_orbit(R, S), extra_periods=-1), ValueError,
     "extra_periods must be at least 0"),
    ("brent-none", lambda: brent(0, None), TypeError, "f must be a callable"),  # type: ignore[arg-type]
    ("floyd-int", lambda: floyd(0, 5), TypeError, "f must be a callable"),  # type: ignore[arg-type]
    ("parse_pattern-none", lambda: parse_pattern(None), TypeError, "pattern must be a str"),  # type: ignore[arg-type]
    ("parse_pattern-wait-above-ring", lambda: parse_pattern("[1:3]", SMALL), ValueError, "asks for wait 3"),
    ("check_pattern-none", lambda: check_pattern(None, "[1]01"), TypeError, "exploration must be an Exploration"),  # type: ignore[arg-type]
    ("check_pattern-int", lambda: check_pattern(explore(SMALL, 2), 5), TypeError, "pattern must be a Pattern"),  # type: ignore[arg-type]
    ("check_pattern-wait-above-ring", lambda: check_pattern(explore(SMALL, 2), "[1:2]"), ValueError,
     "but t_wait = 1: it can never match"),
]


@pytest.mark.parametrize(("call", "kind", "message"), [pytest.param(c, k, m, id=i) for i, c, k, m in API])
def test_api_misuse_names_the_argument(call: Callable[[], object], kind: type[Exception], message: str) -> None:
    with pytest.raises(kind) as info:
        call()
    assert isinstance(info.value, ModelError)  # the CLI reports every ModelError as one line
    assert message in str(info.value)


# --- the memory guard honours the process's own limits ---------------------------------------------

GiB = 2**30


def _fake_system(monkeypatch: pytest.MonkeyPatch, files: dict[str, str],
                 rlimits: dict[int, int] | None = None) -> None:
    """Make ``_resources`` read ``files`` instead of the real ones, and see ``rlimits`` (soft limits)."""
    monkeypatch.setattr(_resources, "_read_file", files.get)
    limits = rlimits or {}
    monkeypatch.setattr(resource, "getrlimit",
                        lambda which: (limits.get(which, resource.RLIM_INFINITY), resource.RLIM_INFINITY))


MEMINFO = {"/proc/meminfo": "MemTotal:  33554432 kB\nMemAvailable:  16777216 kB\n"}  # 16 GiB available


def test_available_memory_is_mem_available_without_other_limits(monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_system(monkeypatch, MEMINFO)
    assert _resources.available_memory() == 16 * GiB


def test_available_memory_honours_rlimit_as_minus_the_address_space_in_use(monkeypatch: pytest.MonkeyPatch) -> None:
    status = {"/proc/self/status": "VmSize:\t  524288 kB\nVmData:\t  262144 kB\n"}
    _fake_system(monkeypatch, {**MEMINFO, **status}, {resource.RLIMIT_AS: 2 * GiB})
    assert _resources.available_memory() == 2 * GiB - GiB // 2
    _fake_system(monkeypatch, {**MEMINFO, **status}, {resource.RLIMIT_DATA: GiB})
    assert _resources.available_memory() == GiB - GiB // 4


def test_available_memory_honours_the_cgroup_v2_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    group = "/sys/fs/cgroup/user.slice/job"
    files = {**MEMINFO, "/proc/self/cgroup": "0::/user.slice/job\n",
             f"{group}/memory.max": f"{4 * GiB}\n", f"{group}/memory.current": f"{GiB}\n",
             "/sys/fs/cgroup/user.slice/memory.max": "max\n", "/sys/fs/cgroup/user.slice/memory.current": "5\n"}
    _fake_system(monkeypatch, files)
    assert _resources.available_memory() == 3 * GiB
    files["/sys/fs/cgroup/user.slice/memory.max"] = f"{2 * GiB}\n"  # a tighter parent
    files["/sys/fs/cgroup/user.slice/memory.current"] = f"{GiB}\n"
    assert _resources.available_memory() == GiB


def test_available_memory_honours_the_cgroup_v2_root_files(monkeypatch: pytest.MonkeyPatch) -> None:
    files = {**MEMINFO, "/proc/self/cgroup": "0::/\n", "/sys/fs/cgroup/memory.max": f"{6 * GiB}\n",
             "/sys/fs/cgroup/memory.current": f"{2 * GiB}\n"}
    _fake_system(monkeypatch, files)
    assert _resources.available_memory() == 4 * GiB


def test_available_memory_honours_the_cgroup_v1_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    files = {**MEMINFO, "/proc/self/cgroup": "4:memory:/docker/abc\n1:cpu:/\n",
             "/sys/fs/cgroup/memory/docker/abc/memory.limit_in_bytes": f"{3 * GiB}\n",
             "/sys/fs/cgroup/memory/memory.limit_in_bytes": "9223372036854771712\n"}  # no limit at the root
    _fake_system(monkeypatch, files)
    assert _resources.available_memory() == 3 * GiB
    del files["/sys/fs/cgroup/memory/docker/abc/memory.limit_in_bytes"]
    assert _resources.available_memory() == 16 * GiB


def test_available_memory_is_the_least_of_all(monkeypatch: pytest.MonkeyPatch) -> None:
    files = {**MEMINFO, "/proc/self/status": "VmSize:\t 1048576 kB\n", "/proc/self/cgroup": "0::/\n",
             "/sys/fs/cgroup/memory.max": f"{8 * GiB}\n", "/sys/fs/cgroup/memory.current": "0\n"}
    _fake_system(monkeypatch, files, {resource.RLIMIT_AS: 4 * GiB})
    assert _resources.available_memory() == 3 * GiB
    _fake_system(monkeypatch, files, {resource.RLIMIT_AS: 64 * GiB})
    assert _resources.available_memory() == 8 * GiB


def test_available_memory_is_never_negative(monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_system(monkeypatch, {**MEMINFO, "/proc/self/status": "VmSize:\t 4194304 kB\n"}, {resource.RLIMIT_AS: GiB})
    assert _resources.available_memory() == 0


def test_states_refuses_up_front_under_an_address_space_limit(tmp_path: Path) -> None:
    limit = GiB  # the interpreter with numpy and sympy loaded uses about a fifth of it

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    argv = ["states", "--sites", "30", "--booths", "2", "--vmax", "3", "--t-wait", "1", "--cars", "15", "--quiet"]
    run = subprocess.run([sys.executable, "-m", "recurrence", *argv], capture_output=True, text=True, cwd=tmp_path,
                         preexec_fn=cap, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"}, check=False, timeout=300)
    assert (run.returncode, run.stdout) == (2, "")
    assert run.stderr.count("\n") == 1 and "S(30, 15) has 347,677,200 states" in run.stderr
    assert "the limit is 0." in run.stderr  # below 1 GiB: the address-space limit, not the machine's memory


WRITERS = {  # every option that writes a file, with a run that is quick when the file is accepted
    "verify --report": lambda out: [*VERIFY, "--claims", "prop3", "--max-sites", "4", "--report", out],
    "scan --csv": lambda out: _with(SCAN, "--csv", out),
    "plot -o": lambda out: ["plot", "basins", "--sites", "3", "--booths", "1", "--vmax", "1", "--t-wait", "1",
                            "--cars", "1", "-o", out],
    "prove --certificate": lambda out: ["prove", "--recurrent", "--booths", "0", "--vmax", "1", "--rule", "fi",
                                        "--pattern", "1100", "--certificate", out],
    "conjecture --plot": lambda out: [*CONJECTURE, "--plot", out],
}

TARGETS = {  # what sits at the output's name, made in the test folder, and the words of the refusal
    "python code": ("helper.py", "never written over or as Python code|cannot tell the format"),
    "a symbolic link": ("link.png", "it is a symbolic link"),
    "a fifo": ("fifo.png", "it is not a regular file"),
    "a results store": ("store.png", "it is a results store"),
}


def _make_target(tmp_path: Path, kind: str) -> Path:
    name = TARGETS[kind][0]
    target = tmp_path / name
    if kind == "python code":
        target.write_text("LIMIT = 3\n")
    elif kind == "a symbolic link":
        (tmp_path / "elsewhere.txt").write_text("kept\n")
        target.symlink_to(tmp_path / "elsewhere.txt")
    elif kind == "a fifo":
        os.mkfifo(target)
    else:
        import sqlite3

        with sqlite3.connect(target) as db:
            db.execute("CREATE TABLE t (x)")
        db.close()
    return target


@pytest.mark.parametrize("kind", sorted(TARGETS))
@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_no_output_is_written_over_code_a_link_a_fifo_or_a_store(
    writer: str, kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    target = _make_target(tmp_path, kind)
    before = _snapshot(tmp_path)
    assert main(WRITERS[writer](str(target))) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and any(words in err for words in TARGETS[kind][1].split("|")), err
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_no_output_is_written_into_the_package(writer: str, capsys: pytest.CaptureFixture[str]) -> None:
    import recurrence

    package = Path(recurrence.__file__).parent
    before = sorted(p.name for p in package.iterdir())
    assert main(WRITERS[writer](str(package / "out.png"))) == 2
    assert "inside the installed package" in capsys.readouterr().err
    assert sorted(p.name for p in package.iterdir()) == before

"""Property-based harness over the command line: random flags and values, inside and outside their ranges.

For every drawn command line it asserts:

- the exit code is 0 or 2 (no crash, no "internal error", no segfault);
- there is no traceback and no uncaught exception;
- no input file changed (SHA-256 before and after);
- no temporary file is left anywhere under the case's folder;
- no child process of the command survives it;
- the command ends within :data:`CASE_TIMEOUT` s (no hang).

The command lines run in a long-lived worker process
(``tests/_cli_fuzz_worker.py``), so a segfault kills only the worker (it is
restarted and the case fails) and each case costs only its own work. Values
inside the allowed ranges are drawn from their cheap part (short durations,
few grains, one or two u*), so that a case takes about a second.

Budget: ``SALTATION_FUZZ_SECONDS`` (default 45 s of cases in CI) and
``SALTATION_FUZZ_EXAMPLES`` (default 300, the most cases drawn). A longer
run on demand, e.g.::

    SALTATION_FUZZ_SECONDS=1800 SALTATION_FUZZ_EXAMPLES=5000 pytest tests/test_cli_fuzz.py

The CI budget draws the same cases every time (derandomised); a longer
budget or ``SALTATION_FUZZ_SEED`` draws new ones.
``SALTATION_FUZZ_COLLECT=FILE.json`` records every failing case in that
file instead of stopping at the first one (to survey failures), and
``SALTATION_FUZZ_SEED`` fixes hypothesis' seed.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

psutil = pytest.importorskip("psutil")

BUDGET_S = float(os.environ.get("SALTATION_FUZZ_SECONDS", "45"))
EXAMPLES = int(os.environ.get("SALTATION_FUZZ_EXAMPLES", "300"))
COLLECT = os.environ.get("SALTATION_FUZZ_COLLECT")
CASE_TIMEOUT = 120.0
LONG = BUDGET_S > 120

HERE = Path(__file__).resolve().parent
INPUTS = {
    "cfg.toml": "seed = 3\n[run]\nduration = 0.1\n",
    "bad.toml": "[grain]\ndiameter = true\n",
    "wind.csv": "time,shear_velocity\n" + "".join(f"{0.25 * i:g},{0.4 + 0.05 * (i % 3):g}\n" for i in range(12)),
    "wind_ts.csv": "time;wind_speed\n2024-05-01T12:00:00Z;6,5\n2024-05-01T12:00:01Z;7,0\n2024-05-01T12:00:02Z;6,0\n",
    "flux.csv": "u*,q\n0.3,0.01\n0.4,0.02\n",
    "profile.csv": "z,wind_speed\n0.1,5.2\n0.5,6.6\n2,7.9\n",
    "fit.nc": "not a netCDF file\n",
    "binary.bin": None,
    "plain.txt": "x\n",
}


# -- the worker -------------------------------------------------------------------------------------
class Worker:
    """A process that runs command lines through the CLI; restarted when it dies."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None
        self.started = 0

    def _start(self) -> None:
        env = dict(os.environ)
        src = str(HERE.parent / "src")
        env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH", "")) if p)
        env.setdefault("NUMBA_CACHE_DIR", str(HERE.parent / ".numba-cache"))
        env["COLUMNS"] = "200"
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "_cli_fuzz_worker.py")], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL, text=True, env=env, start_new_session=True,
        )
        self.started += 1
        line = self.proc.stdout.readline()
        assert json.loads(line).get("ready"), line

    def run(self, argv: list[str], cwd: Path) -> dict:
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        assert self.proc is not None and self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps({"argv": argv, "cwd": str(cwd)}) + "\n")
        self.proc.stdin.flush()
        box: list[str] = []
        t = threading.Thread(target=lambda: box.append(self.proc.stdout.readline()), daemon=True)
        t.start()
        t.join(CASE_TIMEOUT)
        if t.is_alive():
            self.kill()
            return {"exit_code": None, "output": "", "exception": f"hang: no answer within {CASE_TIMEOUT:g} s"}
        if not box or not box[0]:
            rc = self.proc.wait()
            self.proc = None
            return {"exit_code": rc, "output": "", "exception": f"the process died (exit status {rc})"}
        return json.loads(box[0])

    def children(self) -> list:
        if self.proc is None or self.proc.poll() is not None:
            return []
        try:
            return psutil.Process(self.proc.pid).children(recursive=True)
        except psutil.NoSuchProcess:
            return []

    def kill(self) -> None:
        if self.proc is None:
            return
        for c in self.children():
            try:
                c.kill()
            except psutil.NoSuchProcess:
                pass
        self.proc.kill()
        self.proc.wait()
        self.proc = None


@pytest.fixture(scope="module")
def worker():
    w = Worker()
    yield w
    w.kill()


# -- values ------------------------------------------------------------------------------------------
GARBAGE = ["nan", "inf", "-inf", "abc", "", "1e999", "-1e999", "0x10", "1_0", "true", "1,2", " ", "--", "1e-400"]


def _fmt(x) -> str:
    return repr(float(x)) if isinstance(x, float) else str(x)


def num(lo: float, hi: float | None, cheap: float | None = None, lo_open: bool = True):
    """A number flag: inside [lo, cheap] (the cheap part of the range), outside, or garbage.

    ``hi=None``: no upper bound (nothing drawn above the cheap part).
    """
    top = (cheap if hi is None else hi) if cheap is None else (cheap if hi is None else min(hi, cheap))
    inside = st.floats(min_value=lo, max_value=top, allow_nan=False, exclude_min=lo_open).map(_fmt)
    out = [lo - 1.0, -1e300, -0.0] + ([lo] if lo_open else []) + ([] if hi is None else [hi * 10 + 1, 1e300])
    outside = st.sampled_from(out).map(_fmt)
    return st.one_of(inside, inside, outside, st.sampled_from(GARBAGE))


def integer(lo: int, hi: int, cheap: int | None = None):
    top = hi if cheap is None else min(hi, cheap)
    inside = st.integers(lo, top).map(str)
    outside = st.sampled_from([lo - 1, hi + 1, 2**64, -(2**63) - 1, 2**63]).map(str)
    return st.one_of(inside, inside, outside, st.sampled_from(["1.5", "x", "", "1e3", "-"]))


def numlist(lo: float, hi: float, cheap: float | None = None, n: int = 2):
    top = hi if cheap is None else min(hi, cheap)
    good = st.lists(st.floats(min_value=lo, max_value=top, allow_nan=False, exclude_min=True).map(lambda x: f"{x:.6g}"),
                    min_size=1, max_size=n, unique=True).map(",".join)
    bad = st.lists(st.one_of(st.sampled_from(GARBAGE), st.floats(allow_nan=True, allow_infinity=True).map(_fmt)), min_size=1,
                   max_size=3).map(",".join)
    return st.one_of(good, good, good, bad)


def files(*names: str):
    return st.sampled_from([*names, "missing.file", "binary.bin", "plain.txt", "."])


SEED = integer(0, 2**63 - 1)
COMMON = {"--diameter": num(0.0, 0.01), "--density": num(0.0, 25000.0), "--seed": SEED}

#: command -> (flags drawn from, flags always added unless drawn, positional arguments)
COMMANDS: dict[str, tuple[dict, dict, st.SearchStrategy | None]] = {
    "run": ({
        "--ustar": num(0.0, 10.0), **COMMON, "--duration": num(0.0, 1e6, cheap=0.3),
        "--splash": st.sampled_from(["anderson-haff", "kok-renno-2009", "fit.nc", "nope", "missing.nc"]),
        "--preset": st.sampled_from(["earth", "mars", "titan", "venus", "jupiter", ""]),
        "--config": files("cfg.toml", "bad.toml", "wind.csv"),
    }, {"--duration": "0.1"}, None),
    "fluxlaw": ({
        "--ustar": numlist(0.0, 10.0, n=2), **COMMON, "--duration": num(0.0, 1e6, cheap=0.3),
        "--data": files("flux.csv", "profile.csv", "wind.csv"), "--workers": integer(1, 4096, cheap=2),
        "--config": files("cfg.toml", "bad.toml"),
    }, {"--ustar": "0.4", "--duration": "0.2", "--workers": "1"}, None),
    "hysteresis": ({
        "--start": num(1.0, 10.0, cheap=2.0, lo_open=False), "--down": numlist(0.0, 10.0, cheap=1.5, n=1),
        "--up": numlist(0.0, 10.0, cheap=1.5, n=1), "--stage-duration": num(0.0, 1e5, cheap=0.3), **COMMON,
    }, {"--down": "0.9", "--up": "1.0", "--stage-duration": "0.2"}, None),
    "response": ({
        "--from": num(0.0, 10.0), "--to": num(0.0, 10.0), "--ustar": numlist(0.0, 10.0, n=1), "--step": num(0.0, 5.0),
        "--fit-duration": num(0.0, 1e5, cheap=0.5), **COMMON,
    }, {"--from": "0.3", "--to": "0.4", "--fit-duration": "0.3"}, None),
    "gusts": ({
        "--mean-ustar": num(0.0, 10.0, cheap=1.0), "--mean-wind": num(0.0, 100.0, cheap=15.0), "--intensity": num(0.0, 5.0, lo_open=False),
        "--duration": num(0.0, None, cheap=3.0), "--rate": num(0.0, 1e4, cheap=5.0), "--law-points": integer(2, 100, cheap=3),
        "--height": num(0.0, 1000.0), "--wind": files("wind.csv", "wind_ts.csv", "flux.csv"), "--workers": integer(1, 4096, cheap=1),
        "--diameter": num(0.0, 0.01), "--seed": SEED,
    }, {"--mean-ustar": "0.4", "--duration": "2", "--rate": "4", "--law-points": "2"}, None),
    "splash": ({
        "--speeds": numlist(0.0, 20.0, cheap=5.0, n=1), "--angles": numlist(0.0, 90.0, n=1), "--beds": integer(1, 1000, cheap=1),
        "--impacts": integer(1, 100000, cheap=1), "--grains": integer(2, 100000, cheap=40), "--diameter": num(0.0, 0.1),
        "--seed": SEED, "--workers": integer(1, 1024, cheap=1),
    }, {"--speeds": "3", "--angles": "11", "--beds": "1", "--impacts": "1", "--grains": "30", "--workers": "1"}, None),
    "profile-fit": ({
        "--z": numlist(0.0, 1000.0, n=3), "--u": numlist(0.0, 30.0, n=3), "--data": files("profile.csv", "flux.csv", "wind.csv"),
        "--diameter": num(0.0, 0.01),
    }, {"--data": "profile.csv"}, None),
    "report": ({"--title": st.text(max_size=20)}, {}, st.lists(files("a.nc", "cfg.toml"), min_size=1, max_size=2)),
    "config validate": ({}, {}, files("cfg.toml", "bad.toml", "wind.csv").map(lambda f: [f])),
}

OUTPUTS = st.sampled_from([
    "out.nc", "out.nc", "out.nc", "new/sub/out.nc", "plain.txt/out.nc", "x" * 245 + ".nc", ".", "cfg.toml", "wind.csv",
    "flux.csv", "profile.csv", "fit.nc", "a.nc", "out",
])


@st.composite
def command_lines(draw):
    name = draw(st.sampled_from(sorted(COMMANDS)))
    flags, defaults, positional = COMMANDS[name]
    argv = name.split()
    chosen = draw(st.lists(st.sampled_from(sorted(flags)), max_size=4, unique=True)) if flags else []
    for f in chosen:
        argv += [f, draw(flags[f])]
    for f, v in defaults.items():
        if f not in chosen and not (name == "profile-fit" and ("--z" in chosen or "--u" in chosen)):
            argv += [f, v]
    if positional is not None:
        argv += draw(positional)
    if name != "config validate":
        out = draw(OUTPUTS)
        if out != "out" or name != "profile-fit":
            argv += ["-o", out]
        argv.append("--quiet")
    if name not in ("profile-fit", "report", "config validate"):
        argv.append("--figures" if LONG and draw(st.booleans()) else "--no-figures")
    if name == "profile-fit" and draw(st.integers(0, 3)) > 0:
        argv.append("--no-check-layer")
    return argv


# -- the property -----------------------------------------------------------------------------------------
def _digest(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory, worker):
    base = tmp_path_factory.mktemp("fuzz")
    src = base / "inputs"
    src.mkdir()
    for name, text in INPUTS.items():
        if text is None:
            (src / name).write_bytes(bytes(range(256)) * 4)
        else:
            (src / name).write_text(text, encoding="utf-8")
    res = worker.run(["run", "--duration", "0.05", "-o", "a.nc", "--quiet", "--no-figures"], src)
    assert res["exit_code"] == 0, res
    return base


STATS: dict = {"cases": 0, "by_command": {}, "exit_codes": {}, "failures": [], "workers_started": 0}
_T0: list[float] = []


def _named_inputs(argv: list[str], case: Path) -> list[Path]:
    """Files of the sandbox that the command line reads (named in it, except as the output)."""
    out = {argv[i + 1] for i, a in enumerate(argv[:-1]) if a in ("-o", "--output")}
    return [case / a for a in argv if a not in out and (case / a).is_file()]


#: open classes of the reliability work: (label, predicate on argv and answer). A case matching one is
#: counted under that label instead of failing; remove the entry when the class is fixed.
KNOWN_GAPS: list[tuple[str, object]] = [
    # none open: fast winds (refused above twice the grains' fall speed), the figure of a run without transport,
    # impact speeds below 0.1 sqrt(g D) (refused) and small 2-D beds that rolled along the floor for ever
    # (quenched when settling stalls) fail the harness if they return
]


def _check(res: dict, argv: list[str], case: Path, before: dict, worker: Worker) -> list[str]:
    problems = []
    if res["exit_code"] not in (0, 2):
        problems.append(f"exit code {res['exit_code']}")
    if res["exception"]:
        problems.append(f"uncaught {res['exception']}")
    if "Traceback" in res["output"] or "internal error" in res["output"]:
        problems.append("traceback or internal error in the output")
    for p, d in before.items():
        if not p.is_file() or _digest(p) != d:
            problems.append(f"input {p.name} changed")
    left = [str(p.relative_to(case)) for p in case.rglob("*") if p.name.endswith(".tmp")]
    if left:
        problems.append(f"temporary files left: {left}")
    deadline = time.monotonic() + 5.0
    while worker.children() and time.monotonic() < deadline:
        time.sleep(0.1)
    kids = worker.children()
    if kids:
        problems.append(f"{len(kids)} child process(es) survive")
        for c in kids:
            try:
                c.kill()
            except psutil.NoSuchProcess:
                pass
    return problems


_SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, database=None,
    derandomize=not LONG and not os.environ.get("SALTATION_FUZZ_SEED"),  # CI: the same cases every time
    phases=[Phase.explicit, Phase.generate] + ([Phase.shrink] if LONG and not COLLECT else []),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _seeded(f):
    s = os.environ.get("SALTATION_FUZZ_SEED")
    return seed(int(s))(f) if s else f


@_seeded
@_SETTINGS
@given(argv=command_lines())
def test_cli_never_crashes_nor_damages_inputs(worker, sandbox, argv):
    if not _T0:
        _T0.append(time.monotonic())
    if time.monotonic() - _T0[0] > BUDGET_S:
        return
    case = sandbox / f"case{STATS['cases']}"
    shutil.copytree(sandbox / "inputs", case)
    before = {p: _digest(p) for p in _named_inputs(argv, case)}
    res = worker.run(argv, case)
    STATS["cases"] += 1
    STATS["by_command"][argv[0]] = STATS["by_command"].get(argv[0], 0) + 1
    STATS["exit_codes"][str(res["exit_code"])] = STATS["exit_codes"].get(str(res["exit_code"]), 0) + 1
    problems = _check(res, argv, case, before, worker)
    shutil.rmtree(case, ignore_errors=True)
    STATS["workers_started"] = worker.started
    out = " ".join((res["output"] + " " + (res["exception"] or "")).split())
    if problems and res["exit_code"] != 0:
        for label, known in KNOWN_GAPS:
            if known(argv, out):  # type: ignore[operator]
                STATS.setdefault("known", {})[label] = STATS.setdefault("known", {}).get(label, 0) + 1
                problems = []
                break
    if problems:
        rec = {"argv": argv, "problems": problems, "output": " ".join(res["output"].split())[-600:]}
        STATS["failures"].append(rec)
        if COLLECT:
            Path(COLLECT).write_text(json.dumps(STATS, indent=1))
            return
        raise AssertionError(f"saltation {' '.join(argv)}: {'; '.join(problems)}\n{rec['output']}")
    if COLLECT:
        Path(COLLECT).write_text(json.dumps(STATS, indent=1))


def test_harness_ran_cases():
    """The budget ran real cases (guards against a harness that silently skips everything)."""
    if os.environ.get("SALTATION_FUZZ_SECONDS") == "0":
        pytest.skip("fuzz budget set to 0")
    assert STATS["cases"] >= 5, STATS

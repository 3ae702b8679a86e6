"""Mutation check: plant single-line bugs in a copy of the project and see the tests fail.

Each mutant replaces one line of the hot path (loop, sensing, plant, integrators,
friction, fuzzy system, controllers, metrics) with a plausible bug: a flipped sign, an
off-by-one sample, a factor on a gain, a dropped term. For each mutant the script copies
the project into a temporary directory once, edits that copy, and runs a *targeted*
subset of pytest (``-x``: the test files of the mutated module) with a fresh
``NUMBA_CACHE_DIR``, so every compiled kernel is rebuilt from the mutated source (numba's
cache does not notice a change in a callee of another file). A mutant is *killed* when
pytest fails, *survives* when it passes; the unmutated copy must pass every subset first.

Run from the project root (about 6 min on 2 cores; 5–20 s per mutant, most of it
numba recompiling the kernels)::

    .venv/bin/python scripts/mutation_check.py            # all mutants
    .venv/bin/python scripts/mutation_check.py --list     # check the patterns apply
    .venv/bin/python scripts/mutation_check.py zoh-avg tde-commanded   # some of them

It prints one line per mutant and the score table; ``--json FILE`` also writes them.
The five bugs of issue 12 are the mutants marked ``issue 12``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TIMEOUT = 240  # s per mutant; a hang counts as killed (the suite did not pass)

SIMULATION = ("tests/loop/test_simulation.py", "tests/loop/test_sensing.py")
LOOP = SIMULATION
SENSING = (*SIMULATION, "tests/plant/test_realism.py")
PLANT = ("tests/plant/test_plant.py", *SIMULATION, "tests/plant/test_realism.py")
CONTROL = ("tests/controllers/test_fcc.py", "tests/controllers/test_fuzzy.py", *SIMULATION)
METRICS = ("tests/experiments/test_metrics.py",)
SKIP = "not long_noisy_run"  # test_realism's 30-s adaptation run: not a hot-path check


@dataclass(frozen=True)
class Mutant:
    """One planted bug: ``old`` (unique in ``path``) becomes ``new``."""

    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    what: str
    issue: bool = False


M = Mutant
MUTANTS: tuple[Mutant, ...] = (
    # ---------------------------------------------------------------- the loop
    M("tde-commanded", "fcc_pin/loop/simulation.py", "        obs[U, i] = u\n",
      "        obs[U, i] = c\n", LOOP, "TDE sees the commanded, not the applied torque", True),
    M("zoh-avg", "fcc_pin/loop/simulation.py", "            advance(applied)\n",
      "            advance(0.5 * (applied + u_log[max(j - 1, 0)]))\n", LOOP,
      "zero-order hold replaced by ½(u_k + u_{k−1})", True),
    M("runaway-off", "fcc_pin/loop/simulation.py", "runaway = np.abs(dq) > max_velocity",
      "runaway = np.abs(dq) > np.inf", LOOP, "runaway check switched off", True),
    M("divergence-late", "fcc_pin/loop/simulation.py", "t = (offset + start + k) * period",
      "t = (offset + start + k + 1) * period", LOOP, "divergence time one sample late", True),
    M("divergence-last-bad", "fcc_pin/loop/simulation.py", "k, j = np.argwhere(bad)[0]",
      "k, j = np.argwhere(bad)[-1]", LOOP, "reports the last, not the first, bad sample"),
    M("clip-sign", "fcc_pin/loop/simulation.py", "            u = -limit[i]\n",
      "            u = limit[i]\n", LOOP, "lower saturation clips to +limit"),
    M("saturation-count", "fcc_pin/loop/simulation.py",
      "            u = limit[i]\n            saturated[i] += 1\n",
      "            u = limit[i]\n            saturated[i] += 2\n", LOOP,
      "upper saturation counted twice"),
    M("check-every", "fcc_pin/loop/simulation.py", "if j - checked == CHECK_EVERY - 1:",
      "if j - checked == CHECK_EVERY:", LOOP,
      "divergence checked every 65 samples, not 64 (expected equivalent)"),
    # ----------------------------------------------------------------- sensing
    M("fd-half", "fcc_pin/loop/sensing.py",
      "        obs[DDQ, i] = (q[i] - 2.0 * history[0, i] + history[1, i]) * inv_period_sq\n",
      "        obs[DDQ, i] = 0.5 * (q[i] - 2.0 * history[0, i] + history[1, i]) * inv_period_sq\n",
      SENSING, "finite-difference acceleration halved", True),
    M("fd-history-start", "fcc_pin/loop/sensing.py",
      "self._history[1] = q0 - 2.0 * self.period * dq0",
      "self._history[1] = q0 - self.period * dq0", SENSING,
      "position history before t = 0 off by one sample"),
    M("ideal-acc-dropped", "fcc_pin/loop/sensing.py", "        obs[DDQ, i] = acc[i]\n",
      "        obs[DDQ, i] = 0.0\n", SENSING, "ideal TDE acceleration dropped"),
    M("noise-scale", "fcc_pin/loop/sensing.py",
      "self._noise_q = noise.position * rng.standard_normal(shape)",
      "self._noise_q = 2.0 * noise.position * rng.standard_normal(shape)", SENSING,
      "position noise twice its configured σ"),
    M("quantise-truncate", "fcc_pin/loop/sensing.py",
      "qm = math.floor(qm / count + 0.5) * count", "qm = math.floor(qm / count) * count",
      SENSING, "encoder truncates instead of rounding to the nearest count"),
    M("delay-short", "fcc_pin/loop/sensing.py",
      "read = (k - delay) % slots if k >= delay else 0",
      "read = (k - delay + 1) % slots if k >= delay else 0", SENSING,
      "measurement delay one sample short"),
    M("filter-gain", "fcc_pin/loop/sensing.py", "filt[i] += alpha * (a - filt[i])",
      "filt[i] += 0.5 * alpha * (a - filt[i])", SENSING, "acceleration filter gain halved"),
    # ------------------------------------------------------------------- plant
    M("ext-sign", "fcc_pin/plant/plant.py", "self._ext = np.ascontiguousarray(-ext)",
      "self._ext = np.ascontiguousarray(ext)", PLANT, "external torque helps the motor"),
    M("period-mean-acc", "fcc_pin/plant/plant.py",
      "                self.acceleration *= 1.0 / self.period\n",
      "                self.acceleration *= 1.0 / self.h\n", PLANT,
      "explicit schemes' period-mean acceleration divided by h instead of L"),
    M("sticking-zoh-avg", "fcc_pin/plant/plant.py",
      "            np.add(u, ext, out=drive)\n            for _ in range(self.substeps):",
      "            np.add(0.5 * (u + drive - ext), ext, out=drive)\n"
      "            for _ in range(self.substeps):", PLANT,
      "sticking plant averages the held torque with the last one"),
    M("payload-late", "fcc_pin/plant/plant.py",
      "int(np.ceil(payload.time / self.period - 1e-9))",
      "int(np.ceil(payload.time / self.period - 1e-9)) + 1", PLANT,
      "payload attached one period late"),
    # ------------------------------------------------------------- integrators
    M("semi-implicit-half-step", "fcc_pin/plant/integrators.py",
      '    """Advance q̇ ← q̇ + h·q̈, then q ← q + h·q̇ (new q̇), and write τ for the new state."""\n'
      "    for i in range(v.shape[0]):\n        v[i] += h * a[i]\n",
      '    """Advance q̇ ← q̇ + h·q̈, then q ← q + h·q̇ (new q̇), and write τ for the new state."""\n'
      "    for i in range(v.shape[0]):\n        v[i] += 0.5 * h * a[i]\n", PLANT,
      "semi-implicit Euler velocity update with half the step"),
    M("rk4-weight", "fcc_pin/plant/integrators.py", "    w = h / 6.0\n", "    w = h / 5.0\n",
      PLANT, "RK4 combination weight h/5"),
    M("rk4-stage-weight", "fcc_pin/plant/integrators.py", "        qacc[i] += 2.0 * vs[i]\n",
      "        qacc[i] += vs[i]\n", PLANT, "RK4 middle stages weighted 1, not 2"),
    M("sticking-band-half", "fcc_pin/plant/integrators.py",
      "excess = abs(lam) - level[i]", "excess = abs(lam) - 0.5 * level[i]", PLANT,
      "a stuck joint breaks away at half its friction band"),
    M("sticking-position", "fcc_pin/plant/integrators.py",
      "        acc[i] = (v[i] - acc[i]) * inv_h\n        q[i] += h * v[i]\n",
      "        acc[i] = (v[i] - acc[i]) * inv_h\n        q[i] += h * acc[i]\n", PLANT,
      "sticking position update uses the acceleration"),
    M("sticking-mean-acc", "fcc_pin/plant/integrators.py",
      "work[MEAN_ACC, i] = (v[i] - work[V0, i]) * inv_period",
      "work[MEAN_ACC, i] = (v[i] - work[V0, i]) * inv_h", PLANT,
      "sticking period-mean acceleration divided by h instead of L"),
    # ---------------------------------------------------------------- friction
    M("coulomb-sign", "fcc_pin/plant/friction.py", "        f -= coulomb_level(dq, p, i)\n",
      "        f += coulomb_level(dq, p, i)\n", PLANT,
      "Coulomb friction pushes negative velocities"),
    M("viscous-dropped", "fcc_pin/plant/friction.py",
      "    f = p[i, FV] * dq + cogging_torque(q, p, i)\n",
      "    f = cogging_torque(q, p, i)\n", PLANT, "viscous term dropped"),
    M("stribeck-exponent", "fcc_pin/plant/friction.py", "level += extra * math.exp(-r * r)",
      "level += extra * math.exp(-abs(r))", PLANT, "Stribeck curve exp(−|v/vs|)"),
    # ------------------------------------------------------------ fuzzy system
    M("fuzzy-normalisation", "fcc_pin/controllers/fuzzy.py", "        out[j] /= total\n",
      "        out[j] /= total + 1.0\n", CONTROL, "compiled basis not normalised"),
    M("fuzzy-width", "fcc_pin/controllers/fuzzy.py",
      "spacing = 2.0 * s_max / (n_sets - 1)", "spacing = s_max / (n_sets - 1)", CONTROL,
      "set widths halved"),
    # ------------------------------------------------------------- controllers
    M("tde-sign", "fcc_pin/controllers/tde.py",
      "return obs[U, i] - mbar[i] * obs[DDQ, i]", "return obs[U, i] + mbar[i] * obs[DDQ, i]",
      CONTROL, "TDE estimate with +M̄·q̈"),
    M("feedforward-dropped", "fcc_pin/controllers/tde.py",
      "return obs[DDQ_D, i] + kd[i] * de + kp[i] * e", "return kd[i] * de + kp[i] * e",
      CONTROL, "desired acceleration dropped from the injection"),
    M("kp-gain", "fcc_pin/controllers/tde.py", "kd=k1 + k2, kp=k1 * k2",
      "kd=k1 + k2, kp=k1 * k2 * 1.1", CONTROL, "K_P 10 % too large"),
    M("fcc-adaptation-sign", "fcc_pin/controllers/fcc.py", "gain = period * eta[i] * s",
      "gain = -period * eta[i] * s", CONTROL, "adaptation law with the wrong sign"),
    M("fcc-sliding-gain", "fcc_pin/controllers/fcc.py",
      "s = (obs[DQ_D, i] - obs[DQ, i]) + k1[i] * e",
      "s = (obs[DQ_D, i] - obs[DQ, i]) + 2.0 * k1[i] * e", CONTROL,
      "sliding variable with 2·k1"),
    M("fcc-leakage", "fcc_pin/controllers/fcc.py", "decay = 1.0 - period * leak[i]",
      "decay = 1.0 - 2.0 * period * leak[i]", CONTROL, "σ-modification twice as strong"),
    M("fcc-projection-off", "fcc_pin/controllers/fcc.py", "            if value > bound:\n",
      "            if value > 2.0 * bound:\n", CONTROL, "projection clips at twice theta_max"),
    # ----------------------------------------------------------------- metrics
    M("var-ddof", "fcc_pin/runs/metrics.py", '"Var": np.var(error, axis=0)',
      '"Var": np.var(error, axis=0, ddof=1)', METRICS, "sample instead of population variance"),
    M("window-off-by-one", "fcc_pin/runs/metrics.py",
      "start = -(-(n_total - n_window) // result.log_every)",
      "start = -(-(n_total - n_window + 1) // result.log_every)", METRICS,
      "metrics window one sample short"),
    M("improvement-denominator", "fcc_pin/runs/metrics.py",
      "np.where(b > 0, (b - o) / b * 100.0, np.nan)",
      "np.where(b > 0, (b - o) / o * 100.0, np.nan)", METRICS,
      "Remark 4 divided by the other controller's variance"),
    M("chattering-max", "fcc_pin/runs/metrics.py",
      "du = np.abs(np.diff(u, axis=0)).mean(axis=0)",
      "du = np.abs(np.diff(u, axis=0)).max(axis=0)", METRICS, "mean|Δu| computed as max|Δu|"),
)  # fmt: skip


def copy_project(target: Path) -> None:
    """Copy what the tests need (sources, tests, URDFs, docs, pyproject) into ``target``."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", "*.egg-info",
                                    ".hypothesis")  # fmt: skip
    for name in ("fcc_pin", "tests", "urdf", "docs"):
        shutil.copytree(ROOT / name, target / name, ignore=ignore)
    shutil.copy2(ROOT / "pyproject.toml", target / "pyproject.toml")


def environment(copy: Path, cache: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["NUMBA_CACHE_DIR"] = str(cache)  # fresh per run: every kernel recompiled
    env["PYTHONPATH"] = str(copy)  # the copy's fcc_pin before the editable install
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def run_tests(
    copy: Path, tests: tuple[str, ...], cache: Path, select: str | None = None
) -> tuple[bool, str, float]:
    """Run ``pytest -x`` on ``tests`` in ``copy``; (passed, last lines, seconds)."""
    where = SKIP if select is None else f"({SKIP}) and ({select})"
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
           "-p", "no:nbmake", "-o", "addopts=", "--import-mode=importlib", "-k", where,
           *tests]  # fmt: skip
    started = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=copy, env=environment(copy, cache), capture_output=True,
                              text=True, timeout=TIMEOUT, check=False)  # fmt: skip
    except subprocess.TimeoutExpired:
        return False, f"timeout after {TIMEOUT} s", time.perf_counter() - started
    tail = [line for line in proc.stdout.splitlines() if line.strip()][-3:]
    return proc.returncode == 0, " | ".join(tail), time.perf_counter() - started


def check_import(copy: Path, cache: Path) -> None:
    """Make sure the copy's package is the one the tests import."""
    out = subprocess.run([sys.executable, "-c", "import fcc_pin; print(fcc_pin.__file__)"],
                         cwd=copy, env=environment(copy, cache), capture_output=True,
                         text=True, check=True).stdout.strip()  # fmt: skip
    if not out.startswith(str(copy)):
        raise SystemExit(f"the tests would import {out}, not the copy in {copy}")


def apply(copy: Path, mutant: Mutant) -> str:
    """Plant ``mutant`` in ``copy``; returns the original text (to restore)."""
    path = copy / mutant.path
    text = path.read_text()
    count = text.count(mutant.old)
    if count != 1:
        raise ValueError(f"{mutant.name}: pattern found {count} times in {mutant.path}")
    old, new = mutant.old.splitlines(), mutant.new.splitlines()
    if len(old) != len(new) or sum(a != b for a, b in zip(old, new, strict=True)) != 1:
        raise ValueError(f"{mutant.name}: not a single-line mutant")
    path.write_text(text.replace(mutant.old, mutant.new))
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="mutants to run (default: all)")
    parser.add_argument("--list", action="store_true", help="check the patterns, run nothing")
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    parser.add_argument("-k", dest="select", metavar="EXPR",
                        help="only the tests matching this pytest -k expression (to see "
                        "which test kills a mutant)")  # fmt: skip
    args = parser.parse_args(argv)
    chosen = [m for m in MUTANTS if not args.names or m.name in args.names]
    unknown = set(args.names) - {m.name for m in MUTANTS}
    if unknown:
        raise SystemExit(f"unknown mutants: {', '.join(sorted(unknown))}")

    with tempfile.TemporaryDirectory(prefix="fcc-mutants-") as tmp:
        copy = Path(tmp) / "project"
        copy_project(copy)
        for mutant in chosen:  # every pattern must apply before anything runs
            original = apply(copy, mutant)
            (copy / mutant.path).write_text(original)
        if args.list:
            for m in chosen:
                print(f"{m.name:<26} {m.path:<34} {m.what}")
            print(f"{len(chosen)} mutants, every pattern applies once")
            return 0
        check_import(copy, Path(tmp) / "cache-import")

        for tests in sorted({m.tests for m in chosen}):
            ok, tail, seconds = run_tests(copy, tests, Path(tempfile.mkdtemp(dir=tmp)),
                                          args.select)  # fmt: skip
            print(f"baseline {' '.join(tests)}: {'pass' if ok else 'FAIL'} ({seconds:.0f} s)",
                  flush=True)  # fmt: skip
            if not ok:
                raise SystemExit(f"the unmutated project fails its tests: {tail}")

        rows = []
        for mutant in chosen:
            original = apply(copy, mutant)
            try:
                ok, tail, seconds = run_tests(copy, mutant.tests,
                                              Path(tempfile.mkdtemp(dir=tmp)), args.select)
            finally:
                (copy / mutant.path).write_text(original)
            status = "survived" if ok else "killed"
            rows.append({"name": mutant.name, "module": mutant.path, "what": mutant.what,
                         "issue_12": mutant.issue, "status": status, "seconds": seconds,
                         "pytest": tail})  # fmt: skip
            print(f"{status:<9} {mutant.name:<26} {seconds:5.0f} s  {tail}", flush=True)

    killed = sum(r["status"] == "killed" for r in rows)
    print(f"\n{'module':<34}{'killed':>8}{'total':>7}")
    for module in sorted({r["module"] for r in rows}):
        mine = [r for r in rows if r["module"] == module]
        print(f"{module:<34}{sum(r['status'] == 'killed' for r in mine):>8}{len(mine):>7}")
    print(f"{'all':<34}{killed:>8}{len(rows):>7}   score {killed / len(rows):.0%}")
    for r in rows:
        if r["status"] == "survived":
            print(f"survivor: {r['name']} ({r['module']}): {r['what']}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0 if killed >= 0.9 * len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())

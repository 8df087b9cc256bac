"""The 10-D sphere by CMA-ES: pycma and animat measured in alternation.

Each round times pycma's ask/tell loop on the 10-D sphere (x0 = 3, sigma0 = 2, its default
population of 10, a numpy objective over the whole generation) from one seed until f <= 1e-8, as
seconds per generation; right after it, animat's `bench --only cmaes-sphere-10 --runs R --threads 1
--json` (its own median of R runs, each until the run converges). On this shared 2-core machine the
speed of both moves by 2x within seconds, so the comparison is made round by round and reported as
the median and quartiles of the per-round ratios. Needs `pip install cma==4.5.0 numpy`.

    python scripts/interleave_cma.py --rounds 40 target/release/animat
"""
import argparse, json, os, statistics, subprocess, time

import cma
import numpy as np


def pycma_rate(seed):
    es = cma.CMAEvolutionStrategy(10 * [3.0], 2.0,
                                  {"seed": seed, "ftarget": 1e-8, "verbose": -9})
    gens, t0 = 0, time.perf_counter()
    while not es.stop():
        x = es.ask()
        es.tell(x, np.sum(np.asarray(x) ** 2, axis=1).tolist())
        gens += 1
    return gens / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=40)
    ap.add_argument("--runs", type=int, default=5, help="animat runs per round (median)")
    ap.add_argument("binary")
    a = ap.parse_args()
    rows = []
    for r in range(a.rounds):
        peer = pycma_rate(r + 1)
        out = subprocess.run(
            [a.binary, "bench", "--only", "cmaes-sphere-10", "--runs", str(a.runs),
             "--threads", "1", "--json"],
            check=True, capture_output=True, text=True).stdout
        ours = json.loads(out.splitlines()[0])["per_sec"]
        row = {"round": r, "pycma": peer, "animat": ours, "load": os.getloadavg()[0]}
        rows.append(row)
        print(json.dumps(row), flush=True)

    def q(v):
        v = sorted(v)
        return statistics.median(v), v[len(v) // 4], v[(3 * len(v)) // 4]

    med, lo, hi = q([x["animat"] / x["pycma"] for x in rows])
    print(f"pycma {cma.__version__}: median {q([x['pycma'] for x in rows])[0]:.0f} generations/s; "
          f"animat: median {q([x['animat'] for x in rows])[0]:.0f} generations/s")
    print(f"ratio per round: median {med:.1f}x (quartiles {lo:.1f}-{hi:.1f}x, {len(rows)} rounds)")


if __name__ == "__main__":
    main()

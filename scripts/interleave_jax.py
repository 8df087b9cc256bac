"""Rastrigin-30 (N = 200): the JAX baseline and animat binaries measured in alternation.

The JAX baseline's `ga/jax_ga.py` (in the baselines' folder, not in this repository) is imported and its
jit-compiled 200-generation run is timed once per round; right after it, each animat binary runs
`bench --only rastrigin-200 --runs R --threads T --json` (its own median of R runs). On this
shared 2-core machine the speed of both moves by 2x within seconds, so the comparison is made
round by round (a JAX run and the animat runs under the same conditions, well under a second
apart) and reported as the median and quartiles of the per-round ratios.

    python scripts/interleave_jax.py --peers BASELINES_DIR \
        --rounds 40 target/release/animat [other binaries...]
"""
import argparse, json, os, statistics, subprocess, sys, time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--peers", required=True, help="the baselines' folder (holds ga/jax_ga.py)")
    ap.add_argument("--rounds", type=int, default=40)
    ap.add_argument("--runs", type=int, default=5, help="animat runs per round (median)")
    ap.add_argument("--threads", default="2,1", help="thread counts, comma-separated")
    ap.add_argument("binaries", nargs="+")
    a = ap.parse_args()
    sys.path.insert(0, os.path.join(a.peers, "ga"))
    sys.path.insert(0, a.peers)
    import jax
    import jax_ga

    run = jax_ga.make_rastrigin(200, 200)
    jax.block_until_ready(run(jax.random.key(12345)))  # compile
    rows = []
    for r in range(a.rounds):
        t0 = time.perf_counter()
        jax.block_until_ready(run(jax.random.key(r)))
        jax_rate = 200 / (time.perf_counter() - t0)
        row = {"round": r, "jax": jax_rate, "load": os.getloadavg()[0]}
        for b in a.binaries:
            for t in a.threads.split(","):
                out = subprocess.run(
                    [b, "bench", "--only", "rastrigin-200", "--runs", str(a.runs),
                     "--threads", str(t), "--json"],
                    check=True, capture_output=True, text=True).stdout
                row[f"{b}@{t}"] = json.loads(out.splitlines()[0])["per_sec"]
        rows.append(row)
        print(json.dumps(row), flush=True)

    def q(v):
        v = sorted(v)
        return statistics.median(v), v[len(v) // 4], v[(3 * len(v)) // 4]

    print(f"JAX gens/s: median {q([x['jax'] for x in rows])[0]:.0f}")
    for k in rows[0]:
        if "@" in k:
            m = q([x[k] for x in rows])[0]
            med, lo, hi = q([x[k] / x["jax"] for x in rows])
            print(f"{k}: median {m:.0f} gens/s; ratio to JAX per round: median {med:.2f}x "
                  f"(quartiles {lo:.2f}-{hi:.2f}x, {len(rows)} rounds)")


if __name__ == "__main__":
    main()

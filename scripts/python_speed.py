"""The Python package's speed against the Python baselines, measured in one sitting.

    python scripts/python_speed.py WORKLOAD [--runs R]

WORKLOAD is one of

* ``fuzzy-animat``: ``animat.FuzzySystem.eval`` of the baselines' Mamdani controller
  (``tests/data/peers/fuzzy_controller.fll``) on its 10 000 input rows; rows per second
  (``fuzzy-animat-2threads``: with ``threads=2``).
* ``fuzzy-pyfuzzylite``: pyfuzzylite 8's vectorised mode on the same rows (one
  ``engine.process()`` with each input's value a column); run it with pyfuzzylite's Python.
* ``cmaes-animat``: ``animat.minimize`` by CMA-ES of the 10-D sphere with a numpy fitness,
  mean (3, ..., 3), sigma 2, the default population, unbounded, until f <= 1e-8; seconds per
  generation and evaluations to the target, over seeds 1 to R.
* ``cmaes-pycma``: pycma's ask/tell loop on the same problem (the baselines' set-up).
* ``onemax-animat``: ``animat.maximize`` by the GA of OneMax, 100 bits, population 100,
  200 generations, the fitness ``X.sum(axis=1)``, the shipped OneMax experiment's settings;
  generations per second.
* ``onemax-deap``: DEAP 1.4's OneMax with the same settings (the baselines' loop).

Each prints one JSON line: the workload, the median and every run. Run the workloads one after
another in one sitting and compare ratios: the machine is shared and its speed varies.
"""

import argparse
import json
import os
import random
import statistics
import sys
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
PEERS = os.path.join(ROOT, "tests", "data", "peers")


def inputs():
    return np.loadtxt(os.path.join(PEERS, "fuzzy_inputs_first10000.csv"), delimiter=",",
                      skiprows=1)


def out(workload, unit, values, **extra):
    print(json.dumps({"workload": workload, "unit": unit, "median": statistics.median(values),
                      "runs": values, **extra}))


def fuzzy_animat(runs, threads=1):
    import animat

    fs = animat.FuzzySystem.load(os.path.join(PEERS, "fuzzy_controller.fll"))
    x = inputs()
    fs.eval(x[:1000], threads=threads)
    rates = []
    for _ in range(runs):
        t = time.perf_counter()
        y = fs.eval(x, threads=threads)
        rates.append(len(x) / (time.perf_counter() - t))
    name = "fuzzy-animat" if threads == 1 else f"fuzzy-animat-{threads}threads"
    out(name, "rows/s", rates, rows=len(x), nan=int(np.isnan(y).sum()))


def fuzzy_pyfuzzylite(runs):
    import fuzzylite as fl

    engine = fl.FllImporter().from_file(os.path.join(PEERS, "fuzzy_controller.fll"))
    x = inputs()
    ivs = [engine.input_variable(i) for i in range(x.shape[1])]
    o = engine.output_variable(0)

    def once(n):
        for i, v in enumerate(ivs):
            v.value = x[:n, i]
        engine.process()
        return np.asarray(o.value, dtype=float).copy()

    once(1000)
    rates = []
    for _ in range(runs):
        t = time.perf_counter()
        once(len(x))
        rates.append(len(x) / (time.perf_counter() - t))
    out("fuzzy-pyfuzzylite", "rows/s", rates, rows=len(x))


def sphere(X):
    return np.sum(X * X, axis=1)


def cmaes_animat(runs):
    import animat

    per_gen, evals = [], []
    animat.minimize(sphere, [(-1e3, 1e3)] * 10, generations=50, mean=3.0, sigma=2.0,
                    options={"bounds": "none"})
    for seed in range(1, runs + 1):
        t = time.perf_counter()
        r = animat.minimize(sphere, [(-1e3, 1e3)] * 10, generations=100000, seed=seed,
                            target=1e-8, mean=3.0, sigma=2.0, options={"bounds": "none"},
                            max_evaluations=100000)
        dt = time.perf_counter() - t
        per_gen.append(dt / (r.generations + 1))
        evals.append(r.evaluations if r.best_score <= 1e-8 else None)
    reached = [e for e in evals if e is not None]
    out("cmaes-animat", "s/generation", per_gen, reached=len(reached),
        evaluations_median=statistics.median(reached) if reached else None)


def cmaes_pycma(runs):
    import cma

    per_gen, evals = [], []
    for seed in range(1, runs + 1):
        es = cma.CMAEvolutionStrategy(10 * [3.0], 2.0, {"seed": seed, "ftarget": 1e-8,
                                                        "maxfevals": 1e5, "verbose": -9})
        gens, t = 0, time.perf_counter()
        while not es.stop():
            X = es.ask()
            es.tell(X, sphere(np.asarray(X)).tolist())
            gens += 1
        per_gen.append((time.perf_counter() - t) / max(gens, 1))
        if es.result.fbest <= 1e-8:
            evals.append(es.result.evaluations)
    out("cmaes-pycma", "s/generation", per_gen, reached=len(evals),
        evaluations_median=statistics.median(evals) if evals else None, pycma=cma.__version__)


def onemax_animat(runs):
    import animat

    settings = dict(genome="bits", length=100, algorithm="ga", population=100,
                    elitism=1, crossover_rate=0.9, mutation_rate=1.0,
                    selection={"type": "tournament", "size": 3},
                    crossover={"type": "one-point"}, mutation={"type": "bit-flip", "rate": 0.01})
    animat.maximize(lambda X: X.sum(axis=1), generations=20, **settings)
    rates, bests = [], []
    for seed in range(runs):
        t = time.perf_counter()
        r = animat.maximize(lambda X: X.sum(axis=1), generations=200, seed=seed, **settings)
        rates.append(200 / (time.perf_counter() - t))
        bests.append(r.best_score)
    out("onemax-animat", "generations/s", rates, final_best=bests)


def onemax_deap(runs):
    from deap import base, creator, tools

    creator.create("FitMax", base.Fitness, weights=(1.0,))
    creator.create("BitInd", list, fitness=creator.FitMax)
    tb = base.Toolbox()
    tb.register("attr", random.randint, 0, 1)
    tb.register("individual", tools.initRepeat, creator.BitInd, tb.attr, 100)
    tb.register("evaluate", lambda ind: (sum(ind),))
    tb.register("mate", tools.cxOnePoint)
    tb.register("mutate", tools.mutFlipBit, indpb=0.01)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("select", tools.selTournament, tournsize=3)

    def once(gens, n=100, cxpb=0.9, mutpb=1.0):
        pop = tb.population(n=n)
        for ind, fit in zip(pop, map(tb.evaluate, pop)):
            ind.fitness.values = fit
        for _ in range(gens):
            elite = tools.selBest(pop, 1)
            offspring = [tb.clone(i) for i in tb.select(pop, n - 1)]
            for i in range(1, len(offspring), 2):
                if random.random() < cxpb:
                    offspring[i - 1], offspring[i] = tb.mate(offspring[i - 1], offspring[i])
                    del offspring[i - 1].fitness.values, offspring[i].fitness.values
            for i in range(len(offspring)):
                if random.random() < mutpb:
                    (offspring[i],) = tb.mutate(offspring[i])
                    del offspring[i].fitness.values
            invalid = [ind for ind in offspring if not ind.fitness.valid]
            for ind, fit in zip(invalid, map(tb.evaluate, invalid)):
                ind.fitness.values = fit
            pop[:] = elite + offspring
        return tools.selBest(pop, 1)[0].fitness.values[0]

    random.seed(12345)
    once(20)
    rates, bests = [], []
    for seed in range(runs):
        random.seed(seed)
        t = time.perf_counter()
        bests.append(once(200))
        rates.append(200 / (time.perf_counter() - t))
    out("onemax-deap", "generations/s", rates, final_best=bests)


WORKLOADS = {
    "fuzzy-animat": fuzzy_animat,
    "fuzzy-animat-2threads": lambda runs: fuzzy_animat(runs, threads=2),
    "fuzzy-pyfuzzylite": fuzzy_pyfuzzylite,
    "cmaes-animat": cmaes_animat,
    "cmaes-pycma": cmaes_pycma,
    "onemax-animat": onemax_animat,
    "onemax-deap": onemax_deap,
}

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("workload", choices=sorted(WORKLOADS))
    ap.add_argument("--runs", type=int, default=15)
    a = ap.parse_args()
    WORKLOADS[a.workload](a.runs)
    sys.stdout.flush()

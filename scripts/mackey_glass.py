#!/usr/bin/env python3
"""Writes tests/data/tsk/mg_test.csv: the Mackey-Glass test pairs that follow the check pairs.

The series is integrated as the shipped training and check pairs were: dx/dt = 0.2 x(t-17) /
(1 + x(t-17)^10) - 0.1 x(t), x(0) = 1.2, x(t < 0) = 0, fourth-order Runge-Kutta with step 0.1,
the delayed term held fixed over each step, sampled at integer t. Pairs: inputs x(t-18),
x(t-12), x(t-6), x(t), output x(t+6). The check pairs end at t = 1117; the test pairs are
t = 1118..1617 (500 pairs). The script first checks that its series gives the shipped training
and check pairs (to 1e-11) and refuses to write otherwise.

    python3 scripts/mackey_glass.py [tests/data/tsk]
"""

import csv
import os
import sys

STEP = 0.1
DELAY = 17


def series(last_t):
    """x(0), x(1), ..., x(last_t)."""
    n = int(round(last_t / STEP))
    lag = int(round(DELAY / STEP))
    x = [0.0] * (n + 1)
    x[0] = 1.2
    for k in range(n):
        xd = x[k - lag] if k >= lag else 0.0
        push = 0.2 * xd / (1.0 + xd**10)

        def f(v):
            return push - 0.1 * v

        v = x[k]
        k1 = f(v)
        k2 = f(v + STEP / 2 * k1)
        k3 = f(v + STEP / 2 * k2)
        k4 = f(v + STEP * k3)
        x[k + 1] = v + STEP / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return [x[int(round(t / STEP))] for t in range(last_t + 1)]


def pairs(s, first, last):
    return [(s[t - 18], s[t - 12], s[t - 6], s[t], s[t + 6]) for t in range(first, last + 1)]


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join("tests", "data", "tsk")
    s = series(1623)
    shipped = []
    for name in ("mg_train.csv", "mg_check.csv"):
        with open(os.path.join(folder, name)) as f:
            shipped += [[float(c) for c in row] for row in list(csv.reader(f))[1:]]
    worst = max(abs(a - b) for r, q in zip(shipped, pairs(s, 118, 1117)) for a, b in zip(r, q))
    if len(shipped) != 1000 or worst > 1e-11:
        sys.exit(f"the series does not give the shipped pairs (largest difference {worst})")
    path = os.path.join(folder, "mg_test.csv")
    with open(path, "w") as f:
        f.write("x_t18,x_t12,x_t6,x_t,y\n")
        for row in pairs(s, 1118, 1617):
            f.write(",".join(repr(v) for v in row) + "\n")
    print(f"wrote {path} (the shipped pairs agree to {worst:.1e})")


if __name__ == "__main__":
    main()

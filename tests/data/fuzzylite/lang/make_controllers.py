#!/usr/bin/env python3
"""Writes the controllers of this folder: one per term type, norm, activation method, hedge and
variable option of fuzzylite 6's language (see README.md). Run from this folder."""

TERMS = {
    "Triangle": ["0 0.25 0.5", "0.25 0.5 0.75 0.8", "0.5 1 1"],
    "Trapezoid": ["0 0.1 0.3 0.5", "0.2 0.4 0.6 0.8 0.7", "0.5 0.7 0.9 1"],
    "Rectangle": ["0 0.4", "0.3 0.7 0.9", "0.6 1"],
    "Gaussian": ["0.2 0.1", "0.5 0.15 0.8", "0.8 0.1"],
    "GaussianProduct": ["0.1 0.05 0.2 0.1", "0.4 0.1 0.6 0.1 0.7", "0.8 0.1 0.9 0.05"],
    "Bell": ["0.2 0.1 2", "0.5 0.15 3 0.9", "0.8 0.2 1.5"],
    "Cosine": ["0.2 0.4", "0.5 0.5 0.75", "0.8 0.4"],
    "Concave": ["0.3 0.5", "0.7 0.5 0.8", "0.4 0.8"],
    "Ramp": ["0 0.5", "1 0.4 0.9", "0.3 0.7"],
    "Sigmoid": ["0.3 15", "0.5 -20 0.8", "0.7 10"],
    "SigmoidDifference": ["0.2 20 20 0.5", "0.4 15 25 0.7 0.85", "0.6 30 10 0.9"],
    "SigmoidProduct": ["0.2 20 -20 0.5", "0.4 15 -25 0.7 0.85", "0.6 30 -10 0.9"],
    "SShape": ["0 0.5", "0.3 0.8 0.9", "0.5 1"],
    "ZShape": ["0 0.5", "0.3 0.8 0.9", "0.5 1"],
    "PiShape": ["0 0.2 0.3 0.5", "0.2 0.4 0.6 0.8 0.85", "0.5 0.7 0.8 1"],
    "Spike": ["0.2 0.3", "0.5 0.5 0.8", "0.8 0.2"],
    "Binary": ["0.3 1", "0.6 0 0.8", "0.8 1"],
    "Discrete": ["0 0 0.25 1 0.5 0", "0.25 0 0.5 1 0.75 0 0.8", "0.5 0 0.75 0.5 1 1"],
}

TNORMS = ["Minimum", "AlgebraicProduct", "BoundedDifference", "DrasticProduct",
          "EinsteinProduct", "HamacherProduct", "NilpotentMinimum"]
SNORMS = ["Maximum", "AlgebraicSum", "BoundedSum", "DrasticSum", "EinsteinSum", "HamacherSum",
          "NilpotentMaximum", "NormalizedSum", "UnboundedSum"]

AB = """InputVariable: a
  enabled: true
  range: 0 1
  lock-range: false
  term: low Triangle 0 0 0.6
  term: mid Gaussian 0.5 0.2
  term: high Triangle 0.4 1 1
InputVariable: b
  enabled: true
  range: 0 1
  lock-range: false
  term: low Trapezoid 0 0 0.2 0.6
  term: mid Bell 0.5 0.25 2
  term: high Triangle 0.4 1 1
"""


def output(name, terms, defuzzifier="Centroid 200", aggregation="Maximum", default="nan",
           lock_previous="false", lock_range="false", enabled="true", rng="0 1"):
    s = f"OutputVariable: {name}\n  enabled: {enabled}\n  range: {rng}\n"
    s += f"  lock-range: {lock_range}\n  aggregation: {aggregation}\n"
    s += f"  defuzzifier: {defuzzifier}\n  default: {default}\n  lock-previous: {lock_previous}\n"
    for t in terms:
        s += f"  term: {t}\n"
    return s


Y = ["small Triangle 0 0.2 0.5", "medium Trapezoid 0.2 0.4 0.6 0.8", "large Triangle 0.5 0.8 1"]
C = ["c0 Constant 0.1", "c1 Linear 0.5 -0.25 0.3", "c2 Constant 0.9"]
C1 = ["c0 Constant 0.1", "c1 Linear 0.5 0.3", "c2 Constant 0.9"]


def block(rules, conjunction="Minimum", disjunction="Maximum", implication="Minimum",
          activation="General", enabled="true", name=""):
    s = f"RuleBlock: {name}\n  enabled: {enabled}\n  conjunction: {conjunction}\n"
    s += f"  disjunction: {disjunction}\n  implication: {implication}\n  activation: {activation}\n"
    for r in rules:
        s += f"  rule: {r}\n"
    return s


def write(name, text):
    with open(f"{name}.fll", "w") as f:
        f.write(f"Engine: {name}\n" + text)


# One per term type: three terms on an input and on an output, one with a height.
for ty, params in TERMS.items():
    x = "InputVariable: x\n  enabled: true\n  range: 0 1\n  lock-range: false\n"
    for k, p in enumerate(params):
        x += f"  term: t{k} {ty} {p}\n"
    y = output("y", [f"t{k} {ty} {p}" for k, p in enumerate(params)])
    rules = ["if x is t0 then y is t2", "if x is t1 then y is t1", "if x is t2 then y is t0"]
    write(f"term_{ty}", x + y + block(rules))

# Consequent functions: constant, linear, function (also as an input term).
tsk_in = AB.replace("  term: high Triangle 0.4 1 1\n", "  term: high Triangle 0.4 1 1\n", 1)
tsk_in += "InputVariable: c\n  enabled: true\n  range: 0 1\n  lock-range: false\n"
tsk_in += "  term: near Function 1 / (1 + 10 * (x - a) ^ 2)\n  term: far Function 1 - 1 / (1 + 10 * (x - a) ^ 2)\n"
fterms = ["k Constant 0.25", "l Linear 0.5 -0.25 0.75 0.1", "f Function a * b + sin(c) - 0.5 * b ^ 2",
          "g Function x * a + 0.1", "h Function max(a, b) - fabs(c - 0.5) + ~0.25"]
rules = ["if a is low and b is low then wa is k and ws is k",
         "if a is mid and c is near then wa is l and ws is l",
         "if a is high or b is high then wa is f and ws is f",
         "if b is mid and c is far then wa is g and ws is g",
         "if a is mid and b is mid then wa is h and ws is h"]
write("term_Constant_Linear_Function",
      tsk_in + output("wa", fterms, "WeightedAverage TakagiSugeno", "none", rng="-1 2")
      + output("ws", fterms, "WeightedSum Automatic", "none", rng="-1 2")
      + block(rules, "AlgebraicProduct", "Maximum", "none"))

# Tsukamoto: monotonic terms under each type of the weighted defuzzifiers.
mono = ["up Ramp 0 10", "down Ramp 10 0", "rise Sigmoid 5 1.5", "fall Sigmoid 5 -1.5",
        "s SShape 2 8", "z ZShape 2 8", "cu Concave 3 6", "cd Concave 7 4", "tri Triangle 2 5 8"]
x = ("InputVariable: x\n  enabled: true\n  range: 0 1\n  lock-range: false\n"
     "  term: t0 Triangle 0 0 0.4\n  term: t1 Triangle 0.1 0.35 0.6\n"
     "  term: t2 Triangle 0.3 0.55 0.8\n  term: t3 Triangle 0.5 1 1\n  term: t4 Gaussian 0.5 0.3\n")
rules = []
for k, (t0, t1) in enumerate([("up", "s"), ("down", "cu"), ("rise", "z"), ("fall", "cd"), ("tri", "s")]):
    rules.append(f"if x is t{k} then tz is {t0} and ts is {t0} and tw is {t1} and tx is {t1}")
write("tsukamoto",
      x + output("tz", mono, "WeightedAverage Tsukamoto", "none", rng="0 10")
      + output("ts", mono, "WeightedAverage TakagiSugeno", "none", rng="0 10")
      + output("tw", mono, "WeightedSum Automatic", "none", rng="0 10")
      + output("tx", mono, "WeightedAverage Automatic", "none", rng="0 10")
      + block(rules, "Minimum", "Maximum", "none"))

# Defuzzifiers: the integral ones on plateaus and the weighted ones.
ints = ["Centroid 300", "Bisector 300", "SmallestOfMaximum 250", "LargestOfMaximum 250",
        "MeanOfMaximum 250"]
pl = ["lo Trapezoid 0 0.1 0.3 0.4", "mid Trapezoid 0.3 0.45 0.55 0.7", "hi Trapezoid 0.6 0.7 0.9 1"]
outs = "".join(output(f"d{k}", pl, d) for k, d in enumerate(ints))
outs += output("wa", C, "WeightedAverage", "none") + output("ws", C, "WeightedSum", "none")
rules = []
for t, c, a in [("low", "lo", "c0"), ("mid", "mid", "c1"), ("high", "hi", "c2")]:
    rules.append(f"if a is {t} or b is {t} then " + " and ".join(
        [f"d{k} is {c}" for k in range(5)] + [f"wa is {a}", f"ws is {a}"]))
write("defuzzifiers", AB + outs + block(rules, "Minimum", "Maximum", "Minimum"))

# Norms: each t-norm as conjunction and implication, each s-norm as disjunction and aggregation.
and_rules = ["if a is low and b is low then y is small",
             "if a is mid and b is high then y is medium",
             "if a is high and b is mid then y is large",
             "if a is high and b is high and a is mid then y is large with 0.9",
             "if b is low and a is mid then y is medium"]
for t in TNORMS:
    write(f"tnorm_{t}", AB + output("y", Y) + block(and_rules, t, "Maximum", t))
or_rules = [r.replace(" and ", " or ") for r in and_rules]
for s in SNORMS:
    write(f"snorm_{s}", AB + output("y", Y, aggregation=s) + block(or_rules, "Minimum", s, "Minimum"))

# Activation methods.
act_rules = ["if a is low then y is small and w is c0",
             "if a is mid and b is mid then y is medium and w is c1",
             "if a is high then y is large and w is c2",
             "if b is low then y is medium and w is c1",
             "if b is high or a is low then y is small and w is c0",
             "if b is mid then y is large and w is c2 with 0.7"]
acts = {"General": "General", "First": "First 2 0.2", "Last": "Last 2 0.2",
        "Highest": "Highest 2", "Lowest": "Lowest 2", "Proportional": "Proportional"}
for cmp, name in [("<", "lt"), ("<=", "le"), ("==", "eq"), ("!=", "ne"), (">=", "ge"), (">", "gt")]:
    # Equality is tested where degrees are exactly 1 (a trapezoid's plateau).
    acts[f"Threshold_{name}"] = f"Threshold {cmp} {1 if cmp in ('==', '!=') else 0.3}"
for name, a in acts.items():
    write(f"activation_{name}", AB + output("y", Y) + output("w", C, "WeightedAverage", "none")
          + block(act_rules, "Minimum", "Maximum", "Minimum", a))

# Hedges, in antecedents and conclusions.
for h in ["not", "very", "somewhat", "extremely", "seldom"]:
    rules = [f"if a is {h} low then y is small",
             f"if a is mid and b is {h} high then y is {h} medium and w is {h} c1",
             f"if a is {h} very high or b is not {h} low then y is large and w is c2",
             f"if b is {h} mid then y is {h} {h} small and w is c0"]
    write(f"hedge_{h}", AB + output("y", Y) + output("w", C, "WeightedAverage", "none")
          + block(rules, "Minimum", "Maximum", "Minimum"))
rules = ["if a is any then y is small with 0.3",
         "if a is any and b is high then y is large and w is c2",
         "if a is low or b is any then y is medium and w is c1",
         "if a is not any or b is mid then w is c0"]
write("hedge_any", AB + output("y", Y) + output("w", C, "WeightedAverage", "none")
      + block(rules, "AlgebraicProduct", "AlgebraicSum", "Minimum"))

# Variable options.
gap = ("InputVariable: x\n  enabled: true\n  range: 0 1\n  lock-range: false\n"
       "  term: left Triangle 0.1 0.25 0.4\n  term: right Triangle 0.6 0.75 0.9\n")
gap_rules = ["if x is left then y is small and w is c0 and n is small",
             "if x is right then y is large and w is c2 and n is large"]
write("option_default",
      gap + output("y", Y) + output("w", C1, "WeightedAverage", "none")
      + output("n", Y, default="0.25") + block(gap_rules))
write("option_lock_previous",
      gap + output("y", Y, lock_previous="true") + output("w", C1, "WeightedAverage", "none", lock_previous="true")
      + output("n", Y, default="0.25") + block(gap_rules))
lr_in = ("InputVariable: x\n  enabled: true\n  range: 0 1\n  lock-range: true\n"
         "  term: left Triangle -0.5 0 0.4\n  term: right Triangle 0.6 1 1.5\n")
lr_rules = ["if x is left then y is small and w is lo",
            "if x is right then y is large and w is hi"]
write("option_lock_range",
      lr_in + output("y", Y, lock_range="true", rng="0.3 0.7")
      + output("w", ["lo Constant -1", "hi Linear 3 0.5"], "WeightedAverage", "none",
               lock_range="true", rng="-0.5 2")
      + block(lr_rules))
dis = AB.replace("InputVariable: b\n  enabled: true", "InputVariable: b\n  enabled: false")
dis_rules = ["if a is low then y is small and w is c0 and v is small",
             "if a is high or b is high then y is large and w is c2 and v is large",
             "if b is mid then y is medium and w is c1"]
write("option_enabled",
      dis + output("y", Y) + output("w", C, "WeightedAverage", "none")
      + output("v", Y, enabled="false") + block(dis_rules)
      + block(["if a is mid then y is medium and w is c1 and v is medium"], enabled="false",
              name="off"))

# Rule expressions: precedence, parentheses, output variables in antecedents, several blocks.
exp_rules = ["if a is low or b is low and a is mid then y is small",
             "if (a is low or b is low) and a is mid then y is medium",
             "if a is high and (b is mid or (b is high and a is very mid)) then y is large and w is c2",
             "if b is not low and a is not high or a is mid then w is c1"]
chain = ["if y is small then z is large", "if y is large or w is c2 then z is small",
         "if y is medium and b is mid then z is medium"]
write("expressions",
      AB + output("y", Y) + output("w", C, "WeightedAverage", "none") + output("z", Y)
      + block(exp_rules, "AlgebraicProduct", "Maximum", "Minimum", name="first")
      + block(chain, "Minimum", "AlgebraicSum", "AlgebraicProduct", name="chained"))

# Two terms of one name: rules name the first.
dup = output("y", ["same Triangle 0 0.2 0.5", "same Triangle 0.5 0.8 1", "other Triangle 0.3 0.5 0.7"])
write("duplicate_terms", AB + dup + block(["if a is low then y is same", "if a is high then y is other"]))

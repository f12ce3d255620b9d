#!/usr/bin/env python3
"""Reference numbers for `virtuesim analyze`, computed with established implementations.

    python3 scripts/reference_analysis.py            # regenerate tests/fixtures/analysis/
    python3 scripts/reference_analysis.py --responses R.csv --study DIR --out ref.json

(a) Generates the fixture deterministically (numpy seed 17): a study.json in the format
    `virtuesim study` writes (2x2 generosity x honesty, the default survey, short fake video
    names, no captions or metrics) and responses.csv in the study's CSV format: 24
    participants in the balanced Latin square's orders, realistic effects with noise, three
    of them failing the attention check in one video.
(b) Computes the reference with statsmodels / scipy / pandas, independently of the Rust code:
    exclusions; construct scores after reverse coding; Cronbach's alpha by its formula
    (observations = participant x video, sample variances); for every effect the
    multivariate test `MANOVA.from_formula('d_<construct> + ... ~ 1').mv_test()` on the
    participants' contrast scores (its Intercept row is the effect's test); univariate
    follow-ups with `AnovaRM`; means with scipy t intervals; the RQ2 confusion matrix and
    accuracy with `proportion_confint(method='beta')` (Clopper-Pearson). Writes reference.json.

Needs: pip install numpy pandas scipy statsmodels
"""

import argparse
import itertools
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.multivariate.manova import MANOVA
from statsmodels.stats.anova import AnovaRM
from statsmodels.stats.proportion import proportion_confint

ROOT = Path(__file__).resolve().parent.parent
FIXTURE = ROOT / "tests" / "fixtures" / "analysis"
HEADER = [
    "participant", "position", "condition", "item", "construct", "reverse", "response",
    "video_started_at", "video_ended_at", "answered_at", "watch_s", "survey_s",
]
SEED = 17
PARTICIPANTS = 24
ATTENTION_FAILURES = {5: 2, 13: 4, 20: 1}  # participant -> position of the failed video


# ---------------------------------------------------------------- the default survey (RON)

def ron_string(text, key):
    m = re.search(key + r': "((?:[^"\\]|\\.)*)"', text)
    return m.group(1).replace('\\"', '"')


def default_survey():
    """The default survey as the JSON serde writes for `Survey` (parsed from its RON)."""
    text = (ROOT / "assets" / "surveys" / "default.ron").read_text()
    text = "\n".join(l for l in text.splitlines() if not l.lstrip().startswith("//"))
    scale = re.search(r'scale: \(min: (\d+), max: (\d+), low: "([^"]*)", high: "([^"]*)"\)', text)
    constructs = []
    for m in re.finditer(r'\(id: "(\w+)", label: "([^"]*)"(?:, factor: Some\("(\w+)"\))?\)', text):
        constructs.append({"id": m.group(1), "label": m.group(2), "factor": m.group(3)})
    items = []
    for m in re.finditer(
            r'\(id: "(\w+)", text: "([^"]*)", construct: "(\w+)"(, reverse: true)?\)', text):
        items.append({"id": m.group(1), "text": m.group(2), "construct": m.group(3),
                      "reverse": m.group(4) is not None})
    att = re.search(r'attention_check: \(id: "(\w+)", text: "([^"]*)", answer: (\d+), '
                    r'position: (\d+)\)', text)
    return {
        "format": 1,
        "title": ron_string(text, "title"),
        "consent": ron_string(text, "consent"),
        "instructions": ron_string(text, "instructions"),
        "thanks": ron_string(text, "thanks"),
        "scale": {"min": int(scale.group(1)), "max": int(scale.group(2)),
                  "low": scale.group(3), "high": scale.group(4)},
        "constructs": constructs,
        "items": items,
        "attention_check": {"id": att.group(1), "text": att.group(2),
                            "answer": int(att.group(3)), "position": int(att.group(4))},
    }


# ---------------------------------------------------------------- (a) the fixture

CONDITIONS = [  # name, label, generosity weight, honesty weight
    ("baseline", "Generosity off, honesty off", 0.0, 0.0),
    ("generous", "Generosity on, honesty off", 0.35, 0.0),
    ("generous_honest", "Generosity on, honesty on", 0.35, 40.0),
    ("honest", "Generosity off, honesty on", 0.0, 40.0),
]


def balanced_latin_square(names):
    n = len(names)
    rows = []
    for r in range(n):
        row, j, k = [], 0, 0
        for i in range(n):
            if i % 2 == 0:
                v = (r + j) % n
                j += 1
            else:
                k += 1
                v = (r + n - k) % n
            row.append(names[v])
        rows.append(row)
    return rows


def make_design():
    conditions = []
    for name, label, g, h in CONDITIONS:
        conditions.append({
            "condition": name,
            "label": label,
            "video": f"videos/{name}.mp4",
            "duration_s": 60.0,
            "video_blake3": "0" * 64,
            "weights": {"generosity": g, "honesty": h},
            "levels": {"generosity": g > 0, "honesty": h > 0},
            "captions": [],
            "metrics": {},
        })
    return {
        "format": 1,
        "scene": "toolkit",
        "program_version": "fixture",
        "videos_have_audio": True,
        "factors": ["generosity", "honesty"],
        "conditions": conditions,
        "orders": balanced_latin_square([c[0] for c in CONDITIONS]),
        "survey": default_survey(),
    }


# Latent construct means on the 1..7 scale: baseline + effects of the factors.
BASE = {"generosity": 3.0, "honesty": 3.4, "competence": 4.6, "warmth": 3.6}
EFFECT_G = {"generosity": 2.0, "honesty": 0.2, "competence": 0.3, "warmth": 0.9}
EFFECT_H = {"generosity": 0.1, "honesty": 1.7, "competence": 0.2, "warmth": 0.4}
EFFECT_GH = {"generosity": 0.3, "honesty": -0.4, "competence": 0.0, "warmth": 0.2}


def make_responses(design, rng):
    survey = design["survey"]
    lo, hi = survey["scale"]["min"], survey["scale"]["max"]
    levels = {c["condition"]: c["levels"] for c in design["conditions"]}
    shown = [i["id"] for i in survey["items"]]
    shown.insert(survey["attention_check"]["position"], survey["attention_check"]["id"])
    items = {i["id"]: i for i in survey["items"]}
    rows = []
    clock = np.datetime64("2025-03-03T09:00:00")
    for p in range(1, PARTICIPANTS + 1):
        order = design["orders"][(p - 1) % len(design["orders"])]
        person = {k: rng.normal(0.0, 0.7) for k in BASE}  # a participant's own leniency
        sensitivity = rng.uniform(0.5, 1.3)  # how strongly they see the manipulation
        t = clock + np.timedelta64(int(p * 3600), "s")
        for pos, cond in enumerate(order, start=1):
            g = 1.0 if levels[cond]["generosity"] else 0.0
            h = 1.0 if levels[cond]["honesty"] else 0.0
            started = t
            watch = 60.0 + float(rng.uniform(0.0, 0.5))
            ended = started + np.timedelta64(int(watch * 1000), "ms")
            survey_s = round(float(rng.uniform(25.0, 90.0)), 3)
            answered = ended + np.timedelta64(int(survey_s * 1000), "ms")
            t = answered + np.timedelta64(5, "s")
            video_noise = {k: rng.normal(0.0, 0.4) for k in BASE}
            for item_id in shown:
                if item_id == survey["attention_check"]["id"]:
                    answer = survey["attention_check"]["answer"]
                    if ATTENTION_FAILURES.get(p) == pos:
                        answer = int(rng.choice([v for v in range(lo, hi + 1) if v != answer]))
                    construct, reverse, response = "attention_check", False, answer
                else:
                    item = items[item_id]
                    k = item["construct"]
                    latent = (BASE[k] + person[k] + video_noise[k]
                              + sensitivity * (EFFECT_G[k] * g + EFFECT_H[k] * h
                                               + EFFECT_GH[k] * g * h))
                    x = latent + rng.normal(0.0, 0.8)
                    if item["reverse"]:
                        x = hi + lo - x
                    construct, reverse = k, item["reverse"]
                    response = int(np.clip(np.rint(x), lo, hi))
                rows.append([
                    p, pos, cond, item_id, construct, int(reverse), response,
                    f"{started}Z", f"{ended}Z", f"{answered}Z",
                    f"{watch:.3f}", f"{survey_s:.3f}",
                ])
    return rows


# ---------------------------------------------------------------- (b) the reference

def reference(responses, design):
    survey = design["survey"]
    lo, hi = survey["scale"]["min"], survey["scale"]["max"]
    factors = design["factors"]
    conditions = [c["condition"] for c in design["conditions"]]
    levels = {c["condition"]: c["levels"] for c in design["conditions"]}
    constructs = [c["id"] for c in survey["constructs"]]
    att = survey["attention_check"]
    df = pd.read_csv(responses)

    failed = df[(df["item"] == att["id"]) & (df["response"] != att["answer"])]
    excluded = sorted(int(p) for p in failed["participant"].unique())
    data = df[(df["item"] != att["id"]) & (~df["participant"].isin(excluded))].copy()
    included = sorted(int(p) for p in data["participant"].unique())
    n = len(included)
    data["scored"] = np.where(data["reverse"] == 1, hi + lo - data["response"], data["response"])

    # Cronbach's alpha: observations participant x video, sample variances (ddof 1).
    alpha = {}
    for k in constructs:
        wide = data[data["construct"] == k].pivot_table(
            index=["participant", "condition"], columns="item", values="scored")
        kk = wide.shape[1]
        item_var = wide.var(axis=0, ddof=1).sum()
        total_var = wide.sum(axis=1).var(ddof=1)
        alpha[k] = float(kk / (kk - 1) * (1 - item_var / total_var))

    scores = data.groupby(["participant", "condition", "construct"])["scored"].mean()
    scores = scores.unstack("construct")[constructs]  # rows (participant, condition)

    # Every effect: main effects, then interactions (non-empty subsets by size).
    effects = [e for r in range(1, len(factors) + 1) for e in itertools.combinations(factors, r)]
    scale = 2.0 ** (len(factors) - 1)

    def weight(effect, cond):
        return np.prod([1.0 if levels[cond][f] else -1.0 for f in effect]) / scale

    manova, univariate = {}, {}
    rm_tables = {}
    long = scores.stack().rename("score").reset_index()
    for f in factors:
        long[f] = long["condition"].map(lambda c, f=f: "on" if levels[c][f] else "off")
    for k in constructs:
        sub = long[long["construct"] == k]
        rm_tables[k] = AnovaRM(sub, "score", "participant", within=factors).fit().anova_table
    for effect in effects:
        name = "×".join(effect)
        d = sum(weight(effect, c) * scores.xs(c, level="condition") for c in conditions)
        d = d.loc[included]
        dd = d.rename(columns={k: f"d_{k}" for k in constructs})
        formula = " + ".join(dd.columns) + " ~ 1"
        stat = MANOVA.from_formula(formula, data=dd).mv_test().results["Intercept"]["stat"]
        rows = {}
        for key, label in [("wilks", "Wilks' lambda"), ("pillai", "Pillai's trace"),
                           ("hotelling_lawley", "Hotelling-Lawley trace"),
                           ("roy", "Roy's greatest root")]:
            r = stat.loc[label]
            rows[key] = {"value": float(r["Value"]), "f": float(r["F Value"]),
                         "df1": float(r["Num DF"]), "df2": float(r["Den DF"]),
                         "p": float(r["Pr > F"])}
        manova[name] = rows
        univariate[name] = {}
        for k in constructs:
            r = rm_tables[k].loc[":".join(effect)]
            f_val, df2 = float(r["F Value"]), float(r["Den DF"])
            univariate[name][k] = {
                "mean_difference": float(d[k].mean()), "f": f_val, "df1": float(r["Num DF"]),
                "df2": df2, "p": float(r["Pr > F"]), "partial_eta2": f_val / (f_val + df2)}

    tq = stats.t.ppf(0.975, n - 1)
    means = {}
    for c in conditions:
        means[c] = {}
        for k in constructs:
            x = scores.xs(c, level="condition")[k]
            m, sd = float(x.mean()), float(x.std(ddof=1))
            half = tq * sd / np.sqrt(n)
            means[c][k] = {"n": int(len(x)), "mean": m, "sd": sd,
                           "low": m - half, "high": m + half}

    # RQ2: a factor is perceived on when its construct's score is above the participant's
    # own mean of it over the videos (equal: a tie, read as off).
    perceiver = {}
    for f in factors:
        perceiver[f] = [c["id"] for c in survey["constructs"] if c["factor"] == f][0]
    counts = {c: {c2: 0 for c2 in conditions} for c in conditions}
    ties = 0
    for p in included:
        own = scores.loc[p]
        for c in conditions:
            perceived = {}
            for f, k in perceiver.items():
                diff = own.loc[c, k] - own[k].mean()
                if abs(diff) < 1e-9:
                    ties += 1
                perceived[f] = bool(diff > 1e-9)
            match = [c2 for c2 in conditions if levels[c2] == perceived][0]
            counts[c][match] += 1
    correct = sum(counts[c][c] for c in conditions)
    total = sum(sum(r.values()) for r in counts.values())
    low, high = proportion_confint(correct, total, alpha=0.05, method="beta")

    return {
        "produced_by": "scripts/reference_analysis.py (statsmodels MANOVA.mv_test and AnovaRM, "
                       "scipy t quantile, proportion_confint(method='beta'), alpha by formula)",
        "excluded": excluded,
        "included": included,
        "reliability": alpha,
        "manova": manova,
        "univariate": univariate,
        "means": means,
        "confusion": counts,
        "accuracy": {"correct": correct, "total": total, "accuracy": correct / total,
                     "low": float(low), "high": float(high), "chance": 1 / len(conditions),
                     "ties": ties},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--responses", type=Path, help="analyse this file instead of the fixture")
    ap.add_argument("--study", type=Path, help="its study folder (with study.json)")
    ap.add_argument("--out", type=Path, help="where reference.json goes")
    args = ap.parse_args()
    if args.responses is None:
        FIXTURE.mkdir(parents=True, exist_ok=True)
        design = make_design()
        rng = np.random.default_rng(SEED)
        rows = make_responses(design, rng)
        (FIXTURE / "study.json").write_text(json.dumps(design, indent=2, ensure_ascii=False) + "\n")
        with open(FIXTURE / "responses.csv", "w", newline="") as f:
            f.write(",".join(HEADER) + "\n")
            for r in rows:
                f.write(",".join(str(x) for x in r) + "\n")
        responses, out = FIXTURE / "responses.csv", FIXTURE / "reference.json"
    else:
        design = json.loads(((args.study or args.responses.parent) / "study.json").read_text())
        responses = args.responses
        out = args.out or args.responses.with_name("reference.json")
    ref = reference(responses, design)
    out.write_text(json.dumps(ref, indent=2, ensure_ascii=False) + "\n")
    print(f"wrote {out}: {len(ref['included'])} included, excluded {ref['excluded']}, "
          f"accuracy {ref['accuracy']['correct']}/{ref['accuracy']['total']}")
    for e, rows in ref["manova"].items():
        r = rows["pillai"]
        print(f"  {e}: Pillai {r['value']:.4f}, F({r['df1']:g}, {r['df2']:g}) = {r['f']:.3f}, "
              f"p = {r['p']:.3g}")


if __name__ == "__main__":
    main()

"""Write docs/reproduction.md: the paper's claims beside what the committed sweep measured.

    wolfnav bench --scenarios paper --planners all --seeds 30 --workers 2 --out results/paper
    python benchmarks/reproduction.py [--results results/paper] [--out docs/reproduction.md]

Everything in the document is computed from ``results.jsonl`` (and the sweep's time from
``runs.jsonl``); nothing is typed in by hand except the paper's own numbers (Tables 2-3)
and the wording of its claims.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

from wolfnav.bench import load_results
from wolfnav.bench.results import read_runs
from wolfnav.bench.stats import cell_stats, enhancement

# Paper, Table 3: enhancement of MGWO's path length over its rival on each map.
PAPER_CLAIMS = [
    ("paper-map1-free", "wdo", 4.70391, "fuzzy-WDO"),
    ("paper-map2-narrow", "apso", 3.56633, "APSO"),
    ("paper-map3-local-minima", "apso", 5.96183, "APSO"),
    ("paper-map4-trap", "apso", 1.02207, "APSO"),
    ("paper-map5-maze", "apso", 0.903794, "APSO"),
]
PAPER_AVERAGE_APSO = 2.86  # the abstract's average over maps 2-5


def fmt(value: float | None, spec: str = ".2f", none: str = "n/a") -> str:
    """A number, or ``none`` when missing."""
    return none if value is None else format(value, spec)


def _repeats(ran: int, repeated: int) -> str:
    """The sentence on the episodes recorded from another seed, if any."""
    if not repeated:
        return ""
    return (
        f" {ran} episodes were run; the other {repeated} drew nothing from their seed "
        "(a deterministic planner on the noiseless sensor): running them would repeat the "
        "episode of the seed that was run bit for bit, so `wolfnav bench` recorded that "
        "episode for them (`same_as_seed`)."
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results/paper"))
    parser.add_argument("--out", type=Path, default=Path("docs/reproduction.md"))
    args = parser.parse_args(argv)

    records = load_results(args.results)
    cells: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in records:
        cells[(r["scenario"], r["planner"])].append(r)
    planners = sorted({p for _, p in cells})
    seeds = sorted({int(r["seed"]) for r in records})

    # A record repeated from another seed (same_as_seed) carries that episode's timings.
    run_records = [r for r in records if r.get("same_as_seed") is None]
    wall = sum(r.get("wall_s") or 0.0 for r in run_records)
    cpu = sum(r.get("cpu_s") or 0.0 for r in run_records)
    runs = read_runs(args.results)
    ran = sum(int(run.get("episodes_run", 0)) for run in runs)
    repeated = sum(int(run.get("episodes_repeated", 0)) for run in runs)
    if runs and ran + repeated == len(records):
        minutes = sum(float(run.get("episodes_wall_s", 0.0)) for run in runs) / 60
        backends = ", ".join(sorted({str(run.get("backend")) for run in runs}))
        kernels = {run.get("compiled_kernels") for run in runs}
        how = {True: ", compiled", False: ", as Python (`NUMBA_DISABLE_JIT=1`)"}
        how = how.get(kernels.pop(), "") if len(kernels) == 1 else ""
        adds = [ns for run in runs for ns in run.get("numpy_add_ns", [])]
        if adds and len(adds) == 2 * len(runs):
            how += (
                f"; a 10-number NumPy add took {min(adds) / 1000:.2f}-{max(adds) / 1000:.2f} us "
                "at the start and end of the episodes, a rough measure of the machine's speed"
            )
        speed = (
            f"Speed: the sweep's {ran + repeated} episodes took {minutes:.1f} min of wall time "
            f"({len(runs)} run(s) of `wolfnav bench`, on {backends}{how}; "
            "`runs.jsonl`) and "
            f"{cpu / 60:.0f} CPU-minutes in all (mean {cpu / max(ran, 1):.2f} CPU-s per "
            f"episode run).{_repeats(ran, repeated)} "
            "The issue's goal of at most 3 minutes with `--workers 2` is "
            + ("met" if minutes <= 3.0 else "not met")
            + " in this run. This machine's speed drifts over minutes, by up to twice; the "
            "sweep's time follows the probe's reading, so a run in a slower period takes "
            'longer (`docs/design-notes.md`, "Where the sweep\'s time goes now").'
        )
    else:
        speed = (
            f"Speed: the episodes' wall times add up to {wall / 60:.0f} "
            f"min (mean {wall / max(len(records), 1):.2f} s "
            "per episode, measured while other jobs shared the 2 cores), so with `--workers 2` "
            "the sweep takes at least half of that: the 3-minute goal of the issue is not met."
        )

    def stats(scenario: str, planner: str) -> dict:
        return cell_stats(cells.get((scenario, planner), []))

    lines = [
        "# Reproducing the paper's claims",
        "",
        f"Generated by `benchmarks/reproduction.py` from `{args.results}/results.jsonl` "
        f"({len(records)} episodes: the seven built-in scenarios x {len(planners)} planners x "
        f"seeds {seeds[0]}-{seeds[-1]}). Rerun the sweep with "
        "`wolfnav bench --scenarios paper --planners all --seeds 30 --workers 2 "
        "--out results/paper` and this script to regenerate it.",
        "",
        speed,
        "",
        "The paper compares single runs of its own drawings; its pixel lengths cannot be "
        "reproduced. What can be checked is the *enhancement rate* "
        "(L_rival − L_mgwo) / L_rival on the same maps, here on our versions of them, with "
        "the same sensor and budget for every planner, over paired seeds (seeds where both "
        "planners reached the target), with a two-sided Wilcoxon signed-rank test. The "
        "`wdo` swarm planner (wind driven optimization driving the same planner) stands in "
        "for the paper's fuzzy-WDO rival, whose fuzzy rule base is not given.",
        "",
        "## Table 3: path-length enhancement of mgwo",
        "",
        "| map | rival | paper | measured (mean over pairs) | pairs | mgwo shorter in | "
        "Wilcoxon p | holds? |",
        "|---|---|---|---|---|---|---|---|",
    ]
    apso_rates = []
    verdicts = []
    for scenario, rival, claimed, label in PAPER_CLAIMS:
        e = enhancement(cells.get((scenario, "mgwo"), []), cells.get((scenario, rival), []))
        rate, p = e["rate_pct"], e["wilcoxon_p"]
        if rival == "apso" and rate is not None:
            apso_rates.append(rate)
        significant = p is not None and p < 0.05
        if rate is None:
            verdict = "untestable"
        elif rate > 0 and significant:
            verdict = "yes (shorter)" if rate >= 0.5 * claimed else "partly (smaller gain)"
        elif rate < 0 and significant:
            verdict = "no (longer)"
        else:
            verdict = "no (no significant difference)"
        verdicts.append((scenario, label, claimed, rate, verdict))
        lines.append(
            f"| {scenario} | {rival} ({label}) | {claimed:.2f} % | {fmt(rate)} % | "
            f"{e['pairs']} | {e['mgwo_shorter']}/{e['pairs']} | "
            f"{fmt(p, '.3g', e['p_note'] or 'n/a')} | {verdict} |"
        )
    avg = sum(apso_rates) / len(apso_rates) if apso_rates else None
    lines += [
        "",
        f"Average over maps 2-5 against APSO: paper {PAPER_AVERAGE_APSO:.2f} %, measured "
        f"{fmt(avg)} %.",
        "",
        "## Success and safety per planner",
        "",
        "Success rate (reached / episodes), episodes with any collision, and mean length "
        "ratio to the full-knowledge optimum over the reached episodes.",
        "",
        "| scenario | " + " | ".join(planners) + " |",
        "|---|" + "---|" * len(planners),
    ]
    for scenario in sorted({s for s, _ in cells}):
        row = []
        for planner in planners:
            c = stats(scenario, planner)
            if not c["n"]:
                row.append("–")
                continue
            row.append(
                f"{c['reached']}/{c['n']}, coll {round(c['collision_rate'] * c['n'])}, "
                f"{fmt(c['length_ratio_mean'], '.3f', '–')}"
            )
        lines.append(f"| {scenario} | " + " | ".join(row) + " |")

    def success(scenario: str, planner: str) -> str:
        c = stats(scenario, planner)
        return f"{c['reached']}/{c['n']}" if c["n"] else "not run"

    m3, m4 = "paper-map3-local-minima", "paper-map4-trap"
    dyn_o, dyn_t = "paper-dynamic-obstacles", "paper-dynamic-target"
    co, ct = stats(dyn_o, "mgwo"), stats(dyn_t, "mgwo")
    lines += [
        "",
        "## The qualitative claims",
        "",
        f"- **Local minima solved.** mgwo reaches map 3 in {success(m3, 'mgwo')} and map 4 in "
        f"{success(m4, 'mgwo')} episodes. The same planner with the paper's euclidean goal "
        f"term (`mgwo-euclid`) reaches map 3 in {success(m3, 'mgwo-euclid')} and map 4 in "
        f"{success(m4, 'mgwo-euclid')}; the potential field `apf` in {success(m3, 'apf')} and "
        f"{success(m4, 'apf')}. The claim holds for our mgwo because of the geodesic goal "
        "term over the robot's memory, not because of the optimizer: with eq (3) as the paper "
        "writes it, the cup holds the robot whatever the optimizer.",
        f"- **Moving obstacles handled.** mgwo reaches the target in {co['reached']}/{co['n']} "
        f"episodes of `{dyn_o}` with {co['collisions']} collisions in all (minimum clearance "
        f"{fmt(co['min_clearance_min'], '.3f')} m).",
        f"- **Moving target handled.** mgwo catches the target in {ct['reached']}/{ct['n']} "
        f"episodes of `{dyn_t}` with {ct['collisions']} collisions.",
        "",
        "## Which claims hold",
        "",
    ]
    for scenario, label, claimed, rate, verdict in verdicts:
        lines.append(
            f"- {scenario}: the paper's {claimed:.2f} % shorter than {label} — measured "
            f"{fmt(rate)} %: {verdict}."
        )
    swarm = [p for p in ("mgwo", "gwo", "mgwo-a", "mgwo-w", "pso", "apso", "wdo") if p in planners]
    spreads = []
    for scenario, *_ in PAPER_CLAIMS:
        means = [stats(scenario, p)["path_length_mean"] for p in swarm]
        means = [m for m in means if m is not None]
        if len(means) > 1:
            spreads.append((scenario, (max(means) - min(means)) / min(means) * 100.0))
    if spreads:
        worst = max(spreads, key=lambda item: item[1])
        lines += [
            "",
            f"Across the {len(swarm)} swarm planners (the same planner with another optimizer) "
            f"the mean path lengths on a map differ by at most {worst[1]:.2f} % "
            f"({worst[0]}); per map: "
            + ", ".join(f"{name} {value:.2f} %" for name, value in spreads)
            + ". That is the room the optimizer has to make a difference in this planner: "
            "it chooses one heading in a one-dimensional interval every control step.",
        ]
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

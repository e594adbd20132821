"""Statistics of a sweep: per scenario x planner aggregates, SPL (the headline score), the
BARN-style score, the grouping of MovingAI ``.scen`` rows by map, and the paper's Table 3
(mgwo's enhancement rate against each rival with a paired Wilcoxon test).

Everything here is a pure function of the records, grouped and sorted the same way
whatever order they were written in, so a summary reproduces exactly from the file.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wolfnav.bench.config import canonical_json

REFERENCE = "mgwo"
MIN_PAIRS = 6
FAILURE_STATUSES = ("collision", "unreachable", "timeout", "stuck", "error")
_ROW_NAME = re.compile(r"^(?P<map>.+)-row(?P<row>\d+)$")
_DIGITS = re.compile(r"(\d+)")

Record = Mapping[str, Any]


@dataclass(frozen=True, order=True)
class Setting:
    """What the rows of one table share: the scenario (by content), parameters, step limit."""

    scenario: str
    scenario_hash: str
    params: str
    max_steps: int

    @property
    def max_steps_value(self) -> int | None:
        """The step limit, None for the scenario's own."""
        return None if self.max_steps < 0 else self.max_steps


SETTING_COLUMNS = ("scenario", "scenario_hash", "params", "max_steps")


def setting_fields(setting: Setting) -> dict[str, Any]:
    """The :data:`SETTING_COLUMNS` of a setting, as the tables and CSV files give them."""
    return {
        "scenario": setting.scenario,
        "scenario_hash": setting.scenario_hash,
        "params": setting.params,
        "max_steps": setting.max_steps_value,
    }


def setting_of(record: Record) -> Setting:
    """The :class:`Setting` of a record."""
    max_steps = record.get("max_steps")
    return Setting(
        scenario=str(record["scenario"]),
        scenario_hash=str(record["scenario_hash"]),
        params=canonical_json(record.get("params") or {}),
        max_steps=-1 if max_steps is None else int(max_steps),
    )


def natural_key(text: str) -> tuple:
    """A sort key that orders the digit runs of ``text`` by value: row87 before row117."""
    return tuple(int(part) if part.isdigit() else part for part in _DIGITS.split(text))


def setting_order(setting: Setting) -> tuple:
    """The report order of settings: scenario names in natural order, then the rest."""
    return (natural_key(setting.scenario), setting)


@dataclass(frozen=True, order=True)
class MapGroup:
    """The rows of one MovingAI ``.scen`` sweep that share a map, parameters and step limit.

    A scenario named ``<map>-row<k>`` (the name :func:`~wolfnav.world.maps.scenarios.
    scen_scenarios` gives) is row ``k`` of map ``<map>``.
    """

    map: str
    params: str
    max_steps: int


def map_fields(group: MapGroup) -> dict[str, Any]:
    """A map group's ``map``, ``params`` and ``max_steps`` (None for the scenarios' own)."""
    return {
        "map": group.map,
        "params": group.params,
        "max_steps": None if group.max_steps < 0 else group.max_steps,
    }


def row_of(setting: Setting) -> tuple[MapGroup, int] | None:
    """The map group and row number of a ``.scen`` row's setting, None for another scenario."""
    match = _ROW_NAME.match(setting.scenario)
    if match is None:
        return None
    return MapGroup(match["map"], setting.params, setting.max_steps), int(match["row"])


def setting_labels(settings: Iterable[Setting]) -> dict[Setting, str]:
    """Readable, distinct labels: the scenario name, with the hash when a name has several
    contents, the parameters when given and the step limit when overridden."""
    settings = sorted(set(settings))
    hashes: dict[str, set[str]] = {}
    for s in settings:
        hashes.setdefault(s.scenario, set()).add(s.scenario_hash)
    labels = {}
    for s in settings:
        label = s.scenario
        if len(hashes[s.scenario]) > 1:
            label += f" @{s.scenario_hash[:8]}"
        params = json_params(s.params)
        if params:
            label += " [" + ", ".join(f"{k}={v}" for k, v in params.items()) + "]"
        if s.max_steps_value is not None:
            label += f" (max_steps {s.max_steps_value})"
        labels[s] = label
    return labels


def map_groups(settings: Iterable[Setting]) -> dict[MapGroup, list[tuple[int, Setting]]]:
    """The ``.scen`` rows among ``settings`` by map group, each group's rows in numeric order
    and the groups in the order of their first row in ``settings``."""
    out: dict[MapGroup, list[tuple[int, Setting]]] = {}
    for setting in settings:
        found = row_of(setting)
        if found is not None:
            out.setdefault(found[0], []).append((found[1], setting))
    return {
        g: sorted(rows, key=lambda item: (item[0], setting_order(item[1])))
        for g, rows in out.items()
    }


def map_label(group: MapGroup) -> str:
    """A map group's label: the map, with the parameters and the step limit when set."""
    label = group.map
    params = json_params(group.params)
    if params:
        label += " [" + ", ".join(f"{k}={v}" for k, v in params.items()) + "]"
    if group.max_steps >= 0:
        label += f" (max_steps {group.max_steps})"
    return label


def json_params(text: str) -> dict[str, Any]:
    """The parameters of a setting as a dict."""
    return json.loads(text)


def planner_order(names: Iterable[str]) -> list[str]:
    """``mgwo`` first, then the others alphabetically."""
    return sorted(set(names), key=lambda n: (n != REFERENCE, n))


def group_records(records: Iterable[Record]) -> dict[Setting, dict[str, list[Record]]]:
    """Records by setting, then planner, each list sorted by seed; settings and planners
    in their report order."""
    groups: dict[Setting, dict[str, list[Record]]] = {}
    for record in records:
        groups.setdefault(setting_of(record), {}).setdefault(str(record["planner"]), []).append(
            record
        )
    ordered: dict[Setting, dict[str, list[Record]]] = {}
    for setting in sorted(groups, key=setting_order):
        by_planner = groups[setting]
        ordered[setting] = {
            p: sorted(by_planner[p], key=lambda r: int(r["seed"]))
            for p in planner_order(by_planner)
        }
    return ordered


def _finite(values: Iterable[Any]) -> list[float]:
    out = []
    for v in values:
        if v is None or isinstance(v, bool):
            continue
        f = float(v)
        if math.isfinite(f):
            out.append(f)
    return out


def mean(values: Iterable[Any]) -> float | None:
    """Mean of the finite values, None when there are none."""
    xs = _finite(values)
    return math.fsum(xs) / len(xs) if xs else None


def std(values: Iterable[Any]) -> float | None:
    """Sample standard deviation (ddof = 1) of the finite values, None below two."""
    xs = _finite(values)
    if len(xs) < 2:
        return None
    m = math.fsum(xs) / len(xs)
    return math.sqrt(math.fsum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def median(values: Iterable[Any]) -> float | None:
    """Median of the finite values, None when there are none."""
    xs = _finite(values)
    return float(np.median(xs)) if xs else None


def minimum(values: Iterable[Any]) -> float | None:
    """Smallest finite value, None when there are none."""
    xs = _finite(values)
    return min(xs) if xs else None


def maximum(values: Iterable[Any]) -> float | None:
    """Largest finite value, None when there are none."""
    xs = _finite(values)
    return max(xs) if xs else None


def spl_term(record: Record) -> float | None:
    """One episode's term of SPL (Anderson et al. 2018): ``S * l / max(p, l)``.

    ``S`` = 1 when the episode reached the goal without a contact (status ``reached`` and
    no collision), ``l`` the optimal length, ``p`` the driven length. A failure (an error
    included) is 0 whatever ``l``. None when the episode cannot be scored: reached but its
    optimum is unknown (no oracle path) or its path length missing; a non-reached episode
    with an unknown optimum is None too, so that unreachable problems drop out of SPL for
    every planner alike (they are counted as ``spl_excluded``, never scored 0 or 1). A
    path no longer than the optimum (``p <= l``, round-off of the oracle's grid) scores 1.
    """
    status = record.get("status")
    if status == "error":
        return 0.0
    optimal = record.get("optimal_length")
    if optimal is None or isinstance(optimal, bool) or not math.isfinite(float(optimal)):
        return None
    if status != "reached" or int(record.get("collisions") or 0) > 0:
        return 0.0
    length = record.get("path_length")
    if length is None or not math.isfinite(float(length)):
        return None
    optimal, length = max(float(optimal), 0.0), float(length)
    return 1.0 if length <= optimal else optimal / length


def spl(records: Iterable[Record]) -> tuple[float | None, int, int]:
    """SPL of ``records``: the mean of :func:`spl_term` over the episodes it scores; also
    how many it scored and how many it left out (unknown optimum)."""
    terms = [spl_term(r) for r in records]
    scored = [t for t in terms if t is not None]
    value = math.fsum(scored) / len(scored) if scored else None
    return value, len(scored), len(terms) - len(scored)


def barn_score(record: Record) -> float | None:
    """``success x OT / clip(AT, 2 OT, 8 OT)``, OT = optimal length / max speed, AT = sim time.

    0 for a failed episode (an error included), between 1/8 and 1/2 for a reached one;
    None when the optimal length is unknown (no oracle path).
    """
    if record.get("status") == "error":
        return 0.0
    optimal, speed = record.get("optimal_length"), record.get("max_speed")
    if optimal is None or speed is None or not optimal > 0 or not speed > 0:
        return None
    if record.get("status") != "reached":
        return 0.0
    ot = float(optimal) / float(speed)
    at = float(record["sim_time"])
    return ot / min(max(at, 2.0 * ot), 8.0 * ot)


def cell_stats(records: Sequence[Record]) -> dict[str, Any]:
    """Aggregates of one scenario x planner cell (see docs/bench.md for each column)."""
    n = len(records)
    ran = [r for r in records if r.get("status") != "error"]
    reached = [r for r in records if r.get("status") == "reached"]
    counts = {s: sum(1 for r in records if r.get("status") == s) for s in FAILURE_STATUSES}
    scores = [s for s in (barn_score(r) for r in records) if s is not None]
    spl_value, spl_n, spl_excluded = spl(records)
    return {
        "n": n,
        "reached": len(reached),
        "errors": counts["error"],
        "timeouts": counts["timeout"],
        "stuck": counts["stuck"],
        "unreachable": counts["unreachable"],
        "unreachable_wrong": sum(
            1
            for r in records
            if r.get("status") == "unreachable" and _finite([r.get("optimal_length")])
        ),
        "spl": spl_value,
        "spl_n": spl_n,
        "spl_excluded": spl_excluded,
        "success_rate": len(reached) / n if n else None,
        "collision_rate": counts["collision"] / n if n else None,
        "collisions": counts["collision"],
        "path_length_mean": mean(r.get("path_length") for r in reached),
        "path_length_std": std(r.get("path_length") for r in reached),
        "length_ratio_mean": mean(r.get("length_ratio") for r in reached),
        "length_ratio_max": maximum(r.get("length_ratio") for r in reached),
        "steps_mean": mean(r.get("steps") for r in reached),
        "total_turn_mean": mean(r.get("total_turn") for r in reached),
        "min_clearance_mean": mean(r.get("min_clearance") for r in ran),
        "min_clearance_min": minimum(r.get("min_clearance") for r in ran),
        "dithering_mean": mean(r.get("dithering") for r in ran),
        "plan_ms_median": median(r.get("plan_ms_median") for r in ran),
        "plan_ms_p99": median(r.get("plan_ms_p99") for r in ran),
        "score": math.fsum(scores) / len(scores) if scores else None,
        "optimal_length": median(r.get("optimal_length") for r in ran),
        "wall_s_mean": mean(r.get("wall_s") for r in records),
        "cpu_s_mean": mean(r.get("cpu_s") for r in records),
    }


def paired_wilcoxon(rival: Sequence[float], reference: Sequence[float]) -> tuple[float | None, str]:
    """Two-sided Wilcoxon signed-rank p-value of paired lengths, or None and the reason.

    The differences are rounded to 1e-9 m first so that round-off does not split ties.
    """
    d = np.round(np.asarray(rival, dtype=float) - np.asarray(reference, dtype=float), 9)
    if d.size < MIN_PAIRS:
        return None, f"n = {d.size} < {MIN_PAIRS}"
    if not np.any(d != 0):
        return None, "all differences zero"
    from scipy.stats import wilcoxon

    return float(wilcoxon(d).pvalue), ""


def _pair_key(record: Record) -> tuple[str, int]:
    return str(record["scenario_hash"]), int(record["seed"])


def enhancement(reference: Sequence[Record], rival: Sequence[Record]) -> dict[str, Any]:
    """The paper's enhancement rate of ``reference`` (mgwo) over ``rival`` on paired seeds.

    Pairs are the episodes (scenario content and seed: the rows of a ``.scen`` map pool)
    where both reached; ``rate_pct`` = (mean L_rival - mean L_ref) /
    mean L_rival x 100, positive when mgwo drives shorter.
    """
    ref = {_pair_key(r): r for r in reference if r.get("status") == "reached"}
    riv = {_pair_key(r): r for r in rival if r.get("status") == "reached"}
    seeds = sorted(set(ref) & set(riv))
    lr = [float(riv[s]["path_length"]) for s in seeds]
    lm = [float(ref[s]["path_length"]) for s in seeds]
    mean_r, mean_m = mean(lr), mean(lm)
    rate = None
    if mean_r is not None and mean_m is not None and mean_r > 0:
        rate = (mean_r - mean_m) / mean_r * 100.0
    p, note = paired_wilcoxon(lr, lm) if seeds else (None, "no seed where both reached")
    return {
        "pairs": len(seeds),
        "rival_length_mean": mean_r,
        "mgwo_length_mean": mean_m,
        "rate_pct": rate,
        "mgwo_shorter": sum(1 for a, b in zip(lr, lm, strict=True) if b < a),
        "wilcoxon_p": p,
        "p_note": note,
    }

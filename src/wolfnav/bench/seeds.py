"""Which of a sweep's episodes to run, and which to repeat from another seed.

An episode that drew nothing from its seed (a deterministic planner, no sensor noise:
``used_seed`` false in its record) would be the same for every seed of its setting, so its
record stands for the others (:func:`repeated_record`) instead of running them again.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from typing import Any

from wolfnav.bench.config import EpisodeTask


def setting_key(key: tuple) -> tuple:
    """An episode key without its seed: the episodes that differ only in their seed."""
    return key[:3] + key[4:]


def repeated_record(record: Mapping[str, Any], task: EpisodeTask) -> dict[str, Any]:
    """The record of ``task`` from the ``record`` of another seed of its setting, an episode
    that drew nothing from its seed (``used_seed`` false): ``task``'s episode would be the
    same bit for bit, so it is not run. ``same_as_seed`` names the seed that was run; the
    metrics and timings are that episode's."""
    origin = record.get("same_as_seed")
    return {
        **record,
        "seed": task.seed,
        "same_as_seed": record["seed"] if origin is None else origin,
    }


class SeedPlan:
    """Which of a sweep's episodes to run and which to repeat from another seed.

    :meth:`first` gives the tasks to run at once: the first seed of each setting not known
    yet, and every seed of the settings known to use theirs. :attr:`rest` holds the other
    seeds of the settings whose first one is still running, to run or repeat once it is known
    (after all of :meth:`first`'s: a sweep's workers may idle for the longest first episode).
    With ``every_seed`` every episode runs.
    """

    def __init__(self, done: Mapping[tuple, Mapping[str, Any]], every_seed: bool) -> None:
        self.every_seed = every_seed
        self.sources: dict[tuple, Mapping[str, Any]] = {}
        self.seeded: set[tuple] = set()
        if not every_seed:
            for key, record in done.items():
                if record.get("used_seed") is False:
                    self.sources.setdefault(setting_key(key), record)
                elif record.get("used_seed"):
                    self.seeded.add(setting_key(key))
        self.rest: list[EpisodeTask] = []

    def first(self, todo: Sequence[EpisodeTask]) -> list[EpisodeTask]:
        """The tasks to run or repeat now (the others go to :attr:`rest`)."""
        if self.every_seed:
            return list(todo)
        now, probing = [], set()
        for task in todo:
            setting = setting_key(task.key)
            if setting in probing:
                self.rest.append(task)
                continue
            if setting not in self.sources and setting not in self.seeded:
                probing.add(setting)
            now.append(task)
        return now

    def repeats(self, batch: Sequence[EpisodeTask]) -> Iterator[tuple[EpisodeTask, dict]]:
        """The tasks of ``batch`` whose setting has a seedless episode, with their records."""
        for task in batch:  # (no sources with every_seed: see __init__ and learn)
            source = self.sources.get(setting_key(task.key))
            if source is not None:
                yield task, repeated_record(source, task)

    def learn(self, task: EpisodeTask, record: Mapping[str, Any]) -> None:
        """Note a finished episode: when it drew nothing from its seed, it stands for the
        other seeds of its setting."""
        if not self.every_seed and record.get("used_seed") is False:
            self.sources.setdefault(setting_key(task.key), record)

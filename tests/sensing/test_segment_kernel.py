"""The first-blocked-cell walk (``segment_kernel``) answers as the NumPy cell lists do."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.sensing import memory, segment_kernel
from wolfnav.sensing.memory import OccupancyMemory

KERNELS = forms(segment_kernel.first_blocked_loops, segment_kernel.FIRST_BLOCKED)


def _answers(mem, kernel, start, ends, attr="FIRST_BLOCKED"):
    """``segments_clear`` and ``blocked_on`` with ``memory.<attr>`` set to ``kernel``."""
    saved = getattr(memory, attr)
    setattr(memory, attr, kernel)
    try:
        clear = mem.segments_clear(start, ends)
        first = [mem.blocked_on(start, end) for end in ends]
    finally:
        setattr(memory, attr, saved)
    return clear, first


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("cell", [1.0, 0.25])
def test_kernel_equals_numpy_cell_lists(kernel, cell):
    rng = np.random.default_rng(11)
    for density in (0.02, 0.1, 0.3):
        mem = OccupancyMemory((0.0, 0.0, 40 * cell, 30 * cell), cell, 0.0, aligned=True)
        p = mem._pad
        mem._blocked[p:-p, p:-p] = rng.random((mem.height, mem.width)) < density
        for _ in range(20):
            start = rng.uniform(0, 30 * cell, 2)
            # Far, near, axis-parallel, lattice-exact and degenerate (zero-length) segments.
            ends = np.vstack(
                [
                    rng.uniform(0, (40 * cell, 30 * cell), (6, 2)),
                    start + rng.normal(0, 2 * cell, (3, 2)),
                    [start[0], rng.uniform(0, 30 * cell)],
                    [rng.uniform(0, 40 * cell), start[1]],
                    np.round(rng.uniform(0, 30, 2)) * cell,
                    start,
                ]
            ).clip(0, (40 * cell - 1e-9, 30 * cell - 1e-9))
            clear, first = _answers(mem, kernel, start, ends)
            want_clear, want_first = _answers(mem, None, start, ends)
            assert (clear == want_clear).all() and first == want_first
            assert all((f < 0) == c for f, c in zip(first, clear, strict=True))


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_equals_numpy_off_the_grid(kernel):
    """Segments leaving the grid (clipped cells), from outside it, and with non-finite or
    astronomically far ends (the NumPy code answers those)."""
    rng = np.random.default_rng(4)
    mem = OccupancyMemory((-3.0, -2.0, 17.0, 18.0), 1.0, 0.0, aligned=True)
    blocked, pad = mem.padded_blocked
    blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < 0.1
    far = [[np.inf, 3.5], [3.5, -np.inf], [np.nan, 1.0], [1e19, 2.0], [-1e19, -1e19]]
    with np.errstate(invalid="ignore"):
        for _ in range(50):
            start = rng.uniform(-6, 20, 2)
            ends = np.vstack([rng.uniform(-10, 25, (6, 2)), far])
            for batch in (ends[:6], ends):
                clear, first = _answers(mem, kernel, start, batch)
                want_clear, want_first = _answers(mem, None, start, batch)
                assert (clear == want_clear).all() and first == want_first
        clear, first = _answers(mem, kernel, np.array([np.inf, 1.0]), ends[:3])
        want_clear, want_first = _answers(mem, None, np.array([np.inf, 1.0]), ends[:3])
        assert (clear == want_clear).all() and first == want_first


SAMPLED = forms(segment_kernel.first_blocked_sampled_loops, segment_kernel.FIRST_BLOCKED_SAMPLED)


@pytest.mark.parametrize("kernel", SAMPLED)
@pytest.mark.parametrize("cell", [0.3, 0.25, 1.0])
def test_sampled_kernel_equals_numpy_samples(kernel, cell):
    """A memory that is not aligned samples every half cell: same cells, same first one,
    including segments leaving the grid (clipped), from outside it and of zero length."""
    rng = np.random.default_rng(12)
    for density in (0.02, 0.1, 0.3):
        mem = OccupancyMemory((-1.3, 0.7, -1.3 + 40 * cell, 0.7 + 30 * cell), cell, 0.4)
        assert not mem.aligned
        blocked, pad = mem.padded_blocked
        blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < density
        for _ in range(20):
            start = rng.uniform((-3, 0), (-1.3 + 42 * cell, 0.7 + 32 * cell))
            ends = np.vstack(
                [
                    rng.uniform((-3, 0), (-1.3 + 42 * cell, 0.7 + 32 * cell), (6, 2)),
                    start + rng.normal(0, 2 * cell, (3, 2)),
                    [start[0], rng.uniform(0.7, 0.7 + 30 * cell)],
                    start,
                ]
            )
            for batch in (ends, ends[-1:], ends[:0]):
                clear, first = _answers(mem, kernel, start, batch, "FIRST_BLOCKED_SAMPLED")
                want_clear, want_first = _answers(mem, None, start, batch, "FIRST_BLOCKED_SAMPLED")
                # (A batch is sampled as densely as its longest segment needs, so a lone
                # segment's answer may differ from its answer in the batch.)
                assert (clear == want_clear).all() and first == want_first


@pytest.mark.parametrize("kernel", SAMPLED)
def test_sampled_kernel_leaves_non_finite_ends_to_numpy(kernel):
    mem = OccupancyMemory((0.0, 0.0, 10.0, 10.0), 0.3, 0.4)
    blocked, pad = mem.padded_blocked
    out = np.empty(2, dtype=np.intp)
    for bad in ([np.inf, 1.0], [np.nan, 2.0], [1e19, 1.0]):
        ends = np.array([[1.0, 1.0], bad])
        assert not kernel(np.array([5.0, 5.0]), ends, mem.origin, mem.cell, blocked, pad, out)
        assert not kernel(np.array(bad), ends[:1], mem.origin, mem.cell, blocked, pad, out)


ONE = forms(segment_kernel.segment_blocked_sampled_loops, segment_kernel.SEGMENT_BLOCKED_SAMPLED)


@pytest.mark.parametrize("kernel", ONE)
def test_one_segment_kernel_is_segments_clear_of_it(monkeypatch, kernel):
    """``segment_clear`` answers as ``segments_clear`` of a batch of that one segment, off
    the grid too; ends beyond the kernel's reach are left to the NumPy code."""
    rng = np.random.default_rng(4)
    mem = OccupancyMemory((-1.3, 0.7, 10.7, 9.7), 0.3, 0.4)
    blocked, pad = mem.padded_blocked
    blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < 0.05
    answers = []
    monkeypatch.setattr(memory, "SEGMENT_BLOCKED_SAMPLED", kernel)
    for _ in range(400):
        start = rng.uniform((-3, 0), (12, 11))
        end = start + rng.normal(0, 4, 2)
        with monkeypatch.context() as numpy_only:  # the NumPy cell lists, no shared helper
            numpy_only.setattr(memory, "FIRST_BLOCKED_SAMPLED", None)
            want = bool(mem.segments_clear(start, end[None, :])[0])
        assert mem.segment_clear(start, end) == want
        answers.append(want)
    assert 0 < sum(answers) < len(answers)
    for bad in ([np.nan, 1.0], [1e19, 2.0]):
        assert kernel(np.zeros(2), np.array(bad), mem.origin, mem.cell, blocked, pad) == -2

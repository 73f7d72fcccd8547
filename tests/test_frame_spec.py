"""Frame specs (--range) and shards: one small parser, tested as a whole."""
from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from monkey_render.errors import ConfigError
from monkey_render.frame_spec import MAX_FRAME_INDEX, FrameSet, frames_from, parse_frame_spec
from monkey_render.shards import parse_shard


@pytest.mark.parametrize("spec, frames", [
    ("7", [7]),
    ("1-5", [1, 2, 3, 4, 5]),
    ("1-9x2", [1, 3, 5, 7, 9]),
    ("1-10:3", [1, 4, 7, 10]),
    ("3,5,10-12", [3, 5, 10, 11, 12]),
    (" 10-12 , 3 ", [3, 10, 11, 12]),           # any order, spaces ignored
    ("0-10x5,1-11x5", [0, 5, 10, 1, 6, 11]),     # interleaved steps: item by item
    ("5-5", [5]),
])
def test_specs_farm_users_type(spec, frames):
    assert list(parse_frame_spec(spec)) == frames


@pytest.mark.parametrize("spec, words", [
    ("", "range ''"),
    ("20-10", "reversed (20 > 10)"),
    ("1-5,3", "frames appear twice"),
    ("0-10x2,4", "frames appear twice"),
    ("0-10x3,5-20x4", "frames appear twice"),  # 9 is in both
    ("-3", "no negative frames"),
    ("1-5x0", "step must be at least 1"),
    ("1,,2", "range item ''"),
    ("1-", "range item '1-'"),
    ("a-b", "range item 'a-b'"),
    ("1.5", "range item '1.5'"),
    (str(MAX_FRAME_INDEX + 1), "above"),
])
def test_bad_specs_are_refused_naming_the_item(spec, words):
    with pytest.raises(ConfigError) as info:
        parse_frame_spec(spec)
    assert words in str(info.value)


def test_a_huge_stepped_overlap_is_found_without_iterating():
    with pytest.raises(ConfigError, match="twice"):
        parse_frame_spec(f"0-{MAX_FRAME_INDEX}x2,1-{MAX_FRAME_INDEX}x3")  # 4 is in both
    assert len(parse_frame_spec(f"0-{MAX_FRAME_INDEX}x2,1-{MAX_FRAME_INDEX}x2")) == MAX_FRAME_INDEX + 1


# Disjoint items: each is (start, count, step), laid out left to right with gaps.
items = st.lists(st.tuples(st.integers(0, 50), st.integers(1, 30), st.integers(1, 7)),
                 min_size=1, max_size=8)


def _disjoint(parts) -> list[range]:
    ranges, at = [], 0
    for gap, count, step in parts:
        start = at + gap
        ranges.append(range(start, start + (count - 1) * step + 1, step))
        at = ranges[-1][-1] + 1
    return ranges


@given(items)
def test_every_spec_round_trips_and_every_index_appears_once(parts):
    ranges = _disjoint(parts)
    text = ",".join(f"{r[0]}-{r[-1]}x{r.step}" if len(r) > 1 else str(r[0]) for r in ranges)
    frames = parse_frame_spec(text)
    expected = [k for r in ranges for k in r]
    assert list(frames) == expected
    assert len(frames) == len(expected) == len(set(frames))
    assert list(parse_frame_spec(frames.spec())) == expected  # canonical text round-trips


@given(items, st.integers(1, 12))
@settings(max_examples=200)
def test_shards_cover_every_frame_exactly_once_in_contiguous_parts(parts, n):
    frames = parse_frame_spec(",".join(f"{r[0]}-{r[-1]}x{r.step}" for r in _disjoint(parts)))
    shards = [list(frames.shard(i, n)) for i in range(n)]
    assert [k for part in shards for k in part] == list(frames)  # in order, each once
    sizes = [len(part) for part in shards]
    assert max(sizes) - min(sizes) <= 1


@given(items, st.integers(1, 40))
def test_chunks_cover_every_frame_in_order(parts, size):
    frames = parse_frame_spec(",".join(str(r[0]) for r in _disjoint(parts)))
    chunks = frames.chunks(size)
    assert [k for c in chunks for k in c] == list(frames)
    assert all(1 <= len(c) <= size for c in chunks)


def test_frameset_of_indices_groups_runs():
    fs = FrameSet.of([1, 2, 3, 7, 9, 10])
    assert fs.ranges == (range(1, 4), range(7, 8), range(9, 11)) and fs.spec() == "1-3,7,9-10"
    assert list(frames_from(5, 3)) == [5, 6, 7]


@pytest.mark.parametrize("args, env, expected", [
    (("0/3",), {}, (0, 3)),
    ((" 2 / 3 ",), {}, (2, 3)),
    (("auto", 4), {"JOB_COMPLETION_INDEX": "3"}, (3, 4)),
    (("auto",), {"JOB_COMPLETION_INDEX": "1", "MONKEY_RENDER_SHARDS": "2"}, (1, 2)),
    (("auto",), {"SLURM_ARRAY_TASK_ID": "5", "SLURM_ARRAY_TASK_MIN": "1",
                 "SLURM_ARRAY_TASK_COUNT": "8"}, (4, 8)),
    (("auto",), {"SLURM_ARRAY_TASK_ID": "0", "SLURM_ARRAY_TASK_COUNT": "2"}, (0, 2)),
    ((None,), {"JOB_COMPLETION_INDEX": "1"}, None),
])
def test_parse_shard(args, env, expected):
    assert parse_shard(*args, env=env) == expected


@pytest.mark.parametrize("args, env, words", [
    (("3/3",), {}, "needs 0 <= I < N"),
    (("1/0",), {}, "needs 0 <= I < N"),
    (("half",), {}, "give I/N"),
    (("auto",), {}, "neither JOB_COMPLETION_INDEX"),
    (("auto",), {"JOB_COMPLETION_INDEX": "1"}, "--shards N or MONKEY_RENDER_SHARDS"),
    (("auto", 2), {"JOB_COMPLETION_INDEX": "x"}, "JOB_COMPLETION_INDEX='x'"),
    (("auto",), {"SLURM_ARRAY_TASK_ID": "3"}, "SLURM_ARRAY_TASK_COUNT is not"),
    (("auto",), {"SLURM_ARRAY_TASK_ID": "9", "SLURM_ARRAY_TASK_COUNT": "4"}, "9/4"),
])
def test_bad_shards(args, env, words):
    with pytest.raises(ConfigError) as info:
        parse_shard(*args, env=env)
    assert words in str(info.value)

"""Tests of stitchmesh.stages: seconds and peak memory per stage."""

from __future__ import annotations

import gc
import time
from contextlib import contextmanager

import numpy as np

from stitchmesh.stages import Stages, peak_memory, resident_memory


def test_stages_time_nested_blocks_and_see_their_own_memory():
    gc.collect()  # garbage of earlier tests freed during the stage would hide its growth
    stages = Stages()
    with stages("outer"):
        time.sleep(0.02)
        with stages("inner"):
            block = np.ones(160_000_000 // 8)  # 160 MB, touched
            block += 1.0
            time.sleep(0.02)
        del block
    rows = stages.to_dict()
    assert list(rows) == ["outer", "inner"]
    assert rows["inner"]["seconds"] >= 0.02 and rows["outer"]["seconds"] >= 0.02
    if resident_memory():  # Linux: /proc/self/status
        # most of it: memory freed meanwhile lowers the rise (in a whole suite's run a
        # 40 MB block once showed 22 MB)
        assert rows["inner"]["added_bytes"] > 100e6
        assert rows["inner"]["peak_bytes"] >= rows["inner"]["added_bytes"]
    assert peak_memory() > 0


def test_a_progress_bar_becomes_a_stage():
    stages = Stages()
    seen = []

    @contextmanager
    def progress(desc, total=None):
        seen.append(desc)
        yield None

    timed = stages.progress(progress, {"renumbering": "renumber"})
    with timed("renumbering", None):
        pass
    with timed("meshing", 3):
        pass
    assert seen == ["renumbering", "meshing"] and list(stages.to_dict()) == ["renumber"]

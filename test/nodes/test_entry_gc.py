"""freeze_setup_heap: what set-up left tracked is never traversed again; later garbage still is.

The function itself in this process (the freeze undone after each test), and its call in
:func:`~suspension_ros.nodes.entry.run_nodes` in a node process of its own: after the nodes are
created, before the first spin.
"""

from __future__ import annotations

import gc
import os
import subprocess
import sys
import weakref
from collections.abc import Iterator
from pathlib import Path

import pytest

import suspension_ros
from suspension_ros.launching.dds_env import local_dds_env
from suspension_ros.nodes.entry import freeze_setup_heap


class _Cycle:
    def __init__(self) -> None:
        self.me = self


@pytest.fixture
def unfreeze() -> Iterator[None]:
    yield
    gc.unfreeze()  # the rest of the test session collects as usual


def test_it_takes_every_tracked_object_out_of_the_generations(unfreeze: None) -> None:
    kept = [[i] for i in range(1000)]
    before = len(gc.get_objects())
    frozen = freeze_setup_heap()
    assert frozen == gc.get_freeze_count() >= before >= len(kept)
    # Frozen objects are in no generation any more: no later collection traverses them.
    in_generations = {id(o) for o in gc.get_objects()}
    assert id(kept) not in in_generations and id(kept[0]) not in in_generations
    assert len(in_generations) < 100  # what this function and the test allocated since


def test_garbage_of_the_loop_is_still_collected_and_that_of_set_up_is_kept(
    unfreeze: None,
) -> None:
    old = _Cycle()
    gone_old = weakref.ref(old)
    del old  # a reference cycle made before the freeze: frozen with the rest (no collect first)
    freeze_setup_heap()
    new = _Cycle()
    gone_new = weakref.ref(new)
    del new
    gc.collect()
    assert gone_new() is None
    assert gone_old() is not None


CHILD = """
import gc, sys
from rclpy.node import Node
from suspension_ros.nodes import entry

seen = {}


class Done(Node):
    def __init__(self):
        super().__init__('freeze_probe')
        self.done = True  # run_nodes destroys it after its first spin


def first_spin(self, *args, **kwargs):
    seen.setdefault('frozen_at_first_spin', gc.get_freeze_count())
    return real_spin(self, *args, **kwargs)


real_spin = entry.LeanExecutor.spin_once
entry.LeanExecutor.spin_once = first_spin
code = entry.run_nodes([Done], args=[])
print(code, seen['frozen_at_first_spin'])
"""


def test_run_nodes_freezes_the_heap_before_the_first_spin() -> None:
    result = subprocess.run(
        [sys.executable, '-c', CHILD],
        capture_output=True,
        text=True,
        cwd=Path(suspension_ros.__file__).parent.parent,
        env=local_dds_env(base=os.environ),
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    code, frozen = result.stdout.split()
    assert code == '0'
    # rclpy, numpy and the package leave tens of thousands of objects; all of them frozen.
    assert int(frozen) > 10_000, result.stdout

"""The progress bar: on a terminal only, off with --no-progress; messages / total and rate."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import pytest

from suspension_ros.bags import write_run_bag
from suspension_ros.cli import analyze
from suspension_ros.cli.progress import FIRST_DRAW_S, REDRAW_S, ProgressBar
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.scenario import load_scenario


class FakeTerminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_the_bar_shows_messages_total_and_rate_on_a_terminal() -> None:
    out, clock = FakeTerminal(), Clock()
    bar = ProgressBar(out, 'run.mcap', clock=clock)
    bar(1000, 3_000_000)
    assert out.getvalue() == ''  # not before FIRST_DRAW_S: a quick bag shows nothing
    clock.t += FIRST_DRAW_S
    bar(500_000, 3_000_000)
    first = out.getvalue()
    assert first.startswith('\rrun.mcap: [####')
    assert '500,000 / 3,000,000 messages (17 %)' in first
    assert '1.00M msg/s' in first  # 500,000 in 0.5 s
    clock.t += REDRAW_S / 2
    bar(600_000, 3_000_000)
    assert out.getvalue() == first  # not redrawn within REDRAW_S
    clock.t += REDRAW_S
    bar(3_000_000, 3_000_000)
    clock.t += 10.0
    bar.close()
    text = out.getvalue()
    assert text.endswith('\n') and text.count('\n') == 1
    last = text.rstrip('\n').split('\r')[-1]
    assert '3,000,000 / 3,000,000 messages (100 %)' in last and '[' + '#' * 24 + ']' in last
    assert '278k msg/s' in last  # 3,000,000 in 10.8 s, at close


def test_nothing_is_written_when_not_a_terminal_or_switched_off() -> None:
    for stream, enabled in ((io.StringIO(), True), (FakeTerminal(), False)):
        clock = Clock()
        bar = ProgressBar(stream, 'bag', enabled=enabled, clock=clock)
        for k in range(10):
            clock.t += 1.0
            bar(k * 1000, 10_000)
        bar.close()
        assert stream.getvalue() == ''
        assert not bar.active


def test_a_shorter_line_clears_the_longer_one_it_replaces() -> None:
    out, clock = FakeTerminal(), Clock()
    bar = ProgressBar(out, 'b', clock=clock)
    clock.t += 1.0
    bar(10**9, 10**9)
    clock.t += 1.0
    bar(0, 0)
    lines = out.getvalue().split('\r')[1:]
    assert len(lines[1]) == len(lines[0]) and lines[1].endswith(' ')
    assert '0 / 0 messages (0 %)' in lines[1]


@pytest.fixture(scope='module')
def small_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scenario = load_scenario(None, ['duration_s:=0.5'])
    path = tmp_path_factory.mktemp('progress') / 'bag'
    return write_run_bag(path, simulate(scenario), gravity_m_s2=9.80665)


def _stderr_of(monkeypatch: pytest.MonkeyPatch, stream: io.StringIO, argv: list[str]) -> str:
    monkeypatch.setattr(sys, 'stderr', stream)
    # Every redraw due at once: the test bag is read in a fraction of a second.
    monkeypatch.setattr('suspension_ros.cli.progress.FIRST_DRAW_S', 0.0)
    monkeypatch.setattr('suspension_ros.cli.progress.REDRAW_S', 0.0)
    assert analyze.main(argv) == 0
    return stream.getvalue()


def test_suspension_analyze_draws_on_a_terminal_only(
    monkeypatch: pytest.MonkeyPatch, small_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for streaming in ('always', 'never'):
        text = _stderr_of(
            monkeypatch, FakeTerminal(), [str(small_bag), '--json', '--streaming', streaming]
        )
        assert f'\r{small_bag}: [' in text
        assert '2,500 / 2,500 messages (100 %)' in text and text.endswith('\n')
    assert 'messages (' not in _stderr_of(monkeypatch, io.StringIO(), [str(small_bag), '--json'])
    quiet = _stderr_of(monkeypatch, FakeTerminal(), [str(small_bag), '--json', '--no-progress'])
    assert quiet == ''
    assert '"runs"' in capsys.readouterr().out  # the report itself went to stdout

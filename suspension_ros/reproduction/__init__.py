"""Reproduction of the seed papers: run each seed's experiment, put its numbers beside the paper's.

One module per seed (``seed000`` .. ``seed003``), each with ``run(runner) -> SeedResult``; the
runner is the offline loop or the node graph (:mod:`.runner`); :mod:`.report` writes Markdown.
No rclpy here: the graph runner starts the nodes as processes.
"""

from suspension_ros.reproduction.report import format_report
from suspension_ros.reproduction.results import Comparison, SeedResult, Table, difference_percent
from suspension_ros.reproduction.runner import GraphRunner, OfflineRunner, RunLog, Runner

__all__ = [
    'Comparison',
    'GraphRunner',
    'OfflineRunner',
    'RunLog',
    'Runner',
    'SeedResult',
    'Table',
    'difference_percent',
    'format_report',
]

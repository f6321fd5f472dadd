"""``make demo``: passive vs skyhook on the seed 001 quarter car over a cosine bump.

Both runs are recorded to rosbag2 bags under a new folder, the bags are read back and analysed,
and the comparison table is printed: the metrics of each run and the improvement of skyhook over
passive (positive = better).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from suspension_ros.bags import read_run_bag, write_run_bag
from suspension_ros.cli.table import format_metrics_table
from suspension_ros.core.closed_loop import simulate
from suspension_ros.core.errors import SuspensionError
from suspension_ros.core.scenario import load_scenario, scenario_to_yaml
from suspension_ros.metrics import improvements, ride_metrics

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / 'config' / 'quarter_car_bump.yaml'
CONTROLLERS = ('passive', 'skyhook')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='suspension-demo', description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', type=Path, default=DEFAULT_SCENARIO, help='scenario params file')
    parser.add_argument('--out', type=Path, default=Path('out/demo'), help='parent folder of the run folder')
    args = parser.parse_args(argv)

    stem = time.strftime('run-%Y%m%d-%H%M%S')
    run_dir = args.out / stem
    n = 1
    while run_dir.exists():  # two demos in the same second
        n += 1
        run_dir = args.out / f'{stem}-{n}'
    run_dir.mkdir(parents=True)

    runs: dict[str, dict[str, float]] = {}
    try:
        for controller in CONTROLLERS:
            scenario = load_scenario(args.scenario, overrides=[f'controller:type:={controller}'])
            for warning in scenario.warnings:
                print(f'warning: {warning}', file=sys.stderr)
            bag = run_dir / controller
            write_run_bag(
                bag,
                simulate(scenario),
                gravity_m_s2=scenario.plant.gravity_m_s2,
                scenario_yaml=scenario_to_yaml(scenario),
            )
            runs[controller] = ride_metrics(read_run_bag(bag))
    except SuspensionError as exc:
        print(f'suspension-demo: {exc}', file=sys.stderr)
        return 2

    print(f'Scenario {args.scenario}: passive vs skyhook, metrics read back from the recorded bags')
    print(format_metrics_table(runs, {'skyhook': improvements(runs['skyhook'], runs['passive'])}))
    print(f'bags: {run_dir / "passive"}  {run_dir / "skyhook"}')
    print(f'compare them again with: suspension-analyze {run_dir / "skyhook"} --baseline {run_dir / "passive"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

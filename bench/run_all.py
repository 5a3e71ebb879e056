# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
Every benchmark in its quick mode, one after the other; each appends its own section.

Run ``python -m bench.run_all`` (add ``--full`` for the full sizes, ``--no-write`` to only
print). The graph benchmark's experiment wall times are left out of the quick run
unless ``--with-experiment`` is given (two whole experiments would take most of
the five-minute budget on this 2-core machine).
"""

from __future__ import annotations

import argparse
import time

from bench import (art_speed, graph_speed, inprocess, maps, path_quality, recognizer_presets,
                   scaling, startup)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--full', action='store_true', help='full sizes (tens of minutes)')
    ap.add_argument('--with-experiment', action='store_true',
                    help='quick mode too: time the default experiment with each engine')
    ap.add_argument('--no-write', action='store_true')
    a = ap.parse_args(argv)
    quick, write = not a.full, not a.no_write
    times = {}
    for name, fn in (
        ('art_speed', lambda: art_speed.run(quick, write=write)),
        ('scaling', lambda: scaling.run(quick, write=write)),
        ('path_quality', lambda: path_quality.run(quick, write=write)),
        ('recognizer_presets', lambda: recognizer_presets.run(graph=not quick, write=write)),
        (
            'graph_speed',
            lambda: graph_speed.run(quick, write=write, experiment=a.full or a.with_experiment),
        ),
        (
            'startup',        # quick: this tree only; --full: beside the merge base with main
            lambda: startup.run(1 if quick else 3, None if quick else startup.merge_base(),
                                a.full or a.with_experiment, write),
        ),
        (
            'inprocess',      # the in-process experiment's wall; quick: this tree only
            lambda: inprocess.run(2 if quick else 5, None if quick else startup.merge_base(),
                                  write) if (a.full or a.with_experiment) else None,
        ),
        (
            'maps',
            lambda: maps.main((['--quick'] if quick else []) + ([] if write else ['--no-write'])),
        ),
    ):
        t0 = time.perf_counter()
        fn()
        times[name] = time.perf_counter() - t0
    print('wall seconds: ' + ', '.join(f'{k} {v:.0f}' for k, v in times.items())
          + f', total {sum(times.values()):.0f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

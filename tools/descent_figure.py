"""Seed Fig. 16: the altitude-Mach curves of several parachute descents on one figure.

    python tools/descent_figure.py scenarios/mars_lander_50.toml scenarios/mars_lander_50_drogue_delayed.toml \
        scenarios/mars_lander_80.toml scenarios/mars_lander_80_drogue_delayed.toml -o fig16.png

Each argument is a results file (``.h5``) or a scenario (``.toml``, run first into ``--runs``, default
``results/descent``); the figure (:func:`ggncs_mb.post.entry_figures.descent_comparison`) labels each
curve with its scenario's name and impact speed and marks the parachute events. ``--max-altitude-km``
crops it to the descent (default 15 km: the parachutes' part of the seed's figure).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ggncs_mb.pipeline import run_scenario
from ggncs_mb.post.entry_figures import descent_comparison
from ggncs_mb.results import Results
from ggncs_mb.scenario import load_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("inputs", nargs="+", help="results files (.h5) or scenarios (.toml)")
    parser.add_argument("-o", "--output", default="descent.png")
    parser.add_argument("--runs", default="results/descent", help="where the scenarios given are run")
    parser.add_argument("--max-altitude-km", type=float, default=15.0)
    args = parser.parse_args()
    results = []
    for item in args.inputs:
        path = Path(item)
        if path.suffix == ".toml":
            outcome = run_scenario(load_scenario(path), Path(args.runs) / path.stem, progress=False, plots=False)
            path = outcome.results_path
        results.append(Results.load(path))
    print(descent_comparison(results, Path(args.output), max_altitude_km=args.max_altitude_km))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Plans a shipped scene with the amflat Python module and plots the base path and the thrust.

    PYTHONPATH=build/python python3 examples/plan_and_plot.py [--scene SCENE.yaml] [--out plan.png]

(After `cmake --install`, the module is on Debian's sys.path: no PYTHONPATH needed.)
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import amflat  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def limit(report, name):
    """A constraint's bound from report.json's constraints (e.g. thrust_max), or None."""
    return next((c["limit"] for c in report["constraints"] if c["name"] == name), None)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=ROOT / "scenes" / "paper_delivery.yaml")
    parser.add_argument("--out", default="plan.png")
    args = parser.parse_args()

    scene = amflat.load_scene(args.scene)
    result = amflat.plan(scene, trials=0)  # tracked, no robustness trials: about a second
    if not result.feasible:
        raise SystemExit(f"infeasible ({result.stage}): {result.failure}")
    traj = result.trajectory

    fig, (top, thrust) = plt.subplots(1, 2, figsize=(11, 4.5))
    top.plot(traj["x"], traj["y"], label="base")
    top.plot(traj["x"][[0, -1]], traj["y"][[0, -1]], "o", label="start, goal")
    top.set(xlabel="x (m)", ylabel="y (m)", title=f"{scene.name}: base path from above")
    top.set_aspect("equal")
    top.legend()
    thrust.plot(traj["t"], traj["thrust"], label="thrust")
    for name in ("thrust_min", "thrust_max"):
        if (bound := limit(result.report, name)) is not None:
            thrust.axhline(bound, color="gray", linestyle="--", linewidth=1, label=name)
    thrust.legend()
    thrust.set(xlabel="t (s)", ylabel="thrust (N)", title=f"feasible, {result.duration:.2f} s")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"{scene.name}: {result.duration:.3f} s trajectory -> {args.out}")


if __name__ == "__main__":
    main()

"""``froxel batch JOB.json|JOB.yaml``: the command line of batch jobs (registered by app/cli)."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(sub: argparse._SubParsersAction[Any]) -> None:
    p = sub.add_parser(
        "batch",
        help="render a batch job (scenes x cameras x environments x lights x times) to a folder",
        description="Render a batch job into its output folder; frames already complete are "
        "skipped, so an interrupted job resumes where it stopped (docs/data.md).",
    )
    p.add_argument("job", help="the job file (.json, .yaml or .yml)")
    p.add_argument("-o", "--output", default=None, help="output folder (overrides the job's)")
    p.add_argument(
        "--devices",
        default=None,
        metavar="all|0,1",
        help="one worker process per GPU adapter: all of them, or these indices (froxel info)",
    )
    p.add_argument(
        "--ray",
        nargs="?",
        const="local",
        default=None,
        metavar="ADDRESS",
        help="run on Ray: one actor per GPU of the cluster at ADDRESS (ray://host:10001, auto), "
        "or of a local cluster started here when no address is given (needs froxel[ray])",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="with --ray: N actors (default: one per GPU, or 1 on a cluster without GPUs)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")


def cmd_batch(args: argparse.Namespace) -> int:
    from froxel.batch.job import load_job
    from froxel.batch.run import adapter_indices, print_summary, run_job

    if args.ray is not None and args.devices is not None:
        raise ValueError("--ray and --devices do not go together (Ray places the actors)")
    if args.workers is not None and (args.workers < 1 or args.ray is None):
        raise ValueError("--workers takes a positive count and needs --ray")
    job = load_job(args.job, output=args.output)
    devices = None if args.devices is None else adapter_indices(args.devices)
    summary = run_job(
        job,
        devices=devices,
        ray_address=args.ray,
        ray_workers=args.workers,
        progress=not args.no_progress,
    )
    print_summary(summary)
    return 1 if summary.failed else 0

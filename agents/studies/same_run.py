"""Did two runs train identically? python -m agents.studies.same_run RUN_A RUN_B

The check that a change meant to leave behaviour alone (a speed-up) did: train the same
seed before and after it, e.g.
    python -m agents.train --robots 8 --episodes 3 --seed 1 --quiet --out /tmp/before
and compare. metrics.csv must be equal except its timing columns; the checkpoint's
networks and optimizer state must be equal bit for bit. Optimizer state kept per
parameter tensor (checkpoints written before the learner's parameters were flat) is
joined in parameter order first, so old and new checkpoints compare. Where they differ,
the largest absolute difference is printed, to tell float rounding from a real change.
Exit code 0 if identical, 1 if not.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import torch

TIMING = ["wall_time", "transitions_per_s"]


def optimizer_tensors(state: dict) -> dict:
    """Each optimizer state entry (square_avg, grad_avg, ...) as one flat tensor."""
    per_param, order = state["state"], state["param_groups"][0]["params"]
    keys = [k for k, v in per_param[order[0]].items() if k != "step" and torch.is_tensor(v)] if per_param else []
    return {k: torch.cat([per_param[i][k].reshape(-1) for i in order]) for k in keys}


def learner_tensors(learner: dict) -> dict:
    tensors = {}
    for key, value in learner.items():
        if key.endswith("optimizer"):
            tensors.update({f"{key}/{k}": v for k, v in optimizer_tensors(value).items()})
        elif isinstance(value, dict):
            tensors.update({f"{key}/{k}": v for k, v in value.items() if torch.is_tensor(v)})
    return tensors


def compare(a: Path, b: Path) -> bool:
    ma, mb = (pd.read_csv(d / "metrics.csv").drop(columns=TIMING, errors="ignore") for d in (a, b))
    same_metrics = ma.equals(mb)
    print(f"metrics.csv ({len(ma)} and {len(mb)} rows, without {', '.join(TIMING)}): "
          f"{'identical' if same_metrics else 'DIFFERENT'}")
    la, lb = (torch.load(d / "checkpoint.pt", map_location="cpu", weights_only=False)["learner"] for d in (a, b))
    ta, tb = learner_tensors(la), learner_tensors(lb)
    if ta.keys() != tb.keys():
        print(f"checkpoint tensors differ in name: {sorted(set(ta) ^ set(tb))}")
        return False
    differ = {k: (ta[k].double() - tb[k].double()).abs().max().item() for k in ta if not torch.equal(ta[k], tb[k])}
    print(f"checkpoint: {len(ta)} tensors, updates {la.get('updates')} and {lb.get('updates')}: "
          + ("bit-identical" if not differ else f"{len(differ)} differ, max abs diff {max(differ.values()):.3g}"))
    return same_metrics and not differ and la.get("updates") == lb.get("updates")


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print(__doc__.strip().splitlines()[0], file=sys.stderr)
        return 2
    return 0 if compare(Path(args[0]), Path(args[1])) else 1


if __name__ == "__main__":
    sys.exit(main())

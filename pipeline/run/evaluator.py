"""Virtual tests of several model variants at a set of points, each on the
same packings, submitted as one batch through the task cache. Calibration
and the diagnosis loop both evaluate their models here: the packing scatter
cancels in the differences between variants, and a batch keeps every worker
busy."""
import math

import numpy as np

from pipeline.run.scheduler import Progress, run_cached
from pipeline.run.tasks import make_task, task_id


class Evaluator:
    """``client`` is a zero-argument callable returning the dask client
    (opened on first need); ``packings(point)`` how many packings a point
    runs on (default: the study's); ``progress``: a progress line on stderr
    for each batch that computes anything."""

    def __init__(self, study, client, cache_dir, packings=None, progress=False):
        self.study, self.client, self.cache = study, client, cache_dir
        self.packings = packings or (lambda point: study.packings)
        self.progress = (lambda n: Progress(n)) if progress else None
        self.computed = 0
        self.cached = 0

    def tasks(self, model, points):
        """{(point, packing): task} of ``model`` at ``points``."""
        s = self.study
        return {(p, k): make_task(s.spec(p.test, p.angle_deg, p.confinement_mpa, k,
                                         p.slenderness), model)
                for p in points for k in range(self.packings(p))}

    def run(self, variants, points):
        """{label: Model} -> {label: {point: [payload of each packing]}}."""
        per = {label: {key: (task_id(t), t) for key, t in self.tasks(model, points).items()}
               for label, model in variants.items()}
        every = {tid: t for tasks in per.values() for tid, t in tasks.values()}
        payloads, computed = run_cached(self.client, self.cache, every, self.progress)
        self.computed += computed
        self.cached += len(every) - computed
        out = {}
        for label, tasks in per.items():
            got = out[label] = {p: [] for p in points}
            for (p, _), (tid, _) in tasks.items():
                got[p].append(payloads[tid])
        return out


def packing_values(payloads, key):
    """The record value ``key`` of each packing's payload; NaN for a failed run."""
    return np.array([p["record"][key] if p["status"] == "ok" else math.nan
                     for p in payloads], float)

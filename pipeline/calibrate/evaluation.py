"""A calibration's model values at its angle: for each material of a batch,
the packing means of UCS, E_t50 and Brazilian strength and the Mohr-Coulomb
fit of the mean peak stresses, evaluated by the shared Evaluator."""
import numpy as np

from pipeline.run.evaluator import Evaluator
from pipeline.spec.envelope import mohr_coulomb
from pipeline.spec.microparameters import to_model
from pipeline.spec.points import TESTS, points_at
from pipeline.spec.quantities import RECORD_KEYS


class AngleEvaluator:
    """Model properties at one angle for batches of user-unit materials. The
    Brazilian strength may average more packings (``brazilian_packings``) than
    the rest: it scatters most between packings and costs least. ``progress``:
    a progress line on stderr for each batch that computes anything."""

    def __init__(self, study, client, cache_dir, angle, confinements, packings,
                 brazilian_packings=None, progress=False):
        self.study, self.client = study, client
        self.angle, self.confs, self.packings = angle, tuple(confinements), packings
        self.brazilian_packings = brazilian_packings or packings
        self.evaluator = Evaluator(study, lambda: client, cache_dir,
                                   lambda point: self.packings_of(point.test), progress)

    @property
    def computed(self):
        return self.evaluator.computed

    @property
    def cached(self):
        return self.evaluator.cached

    def points(self, tests):
        return points_at(self.angle, (0.0,) + self.confs, tests)

    def packings_of(self, test):
        return self.brazilian_packings if test == "brazilian" else self.packings

    def fits_at_once(self, materials, tests):
        """Whether a batch of ``materials`` runs in one round of the workers."""
        slots = sum(self.client.nthreads().values())
        return materials * sum(self.packings_of(p.test) for p in self.points(tests)) <= slots

    def batch(self, materials, tests=TESTS):
        variants = {k: to_model(m, self.study.effects) for k, m in enumerate(materials)}
        out = self.evaluator.run(variants, self.points(tests))
        return [self._properties(out[k]) for k in range(len(materials))]

    def _properties(self, by_point):
        payloads = [p for runs in by_point.values() for p in runs]
        failed = [p["reason"] for p in payloads if p["status"] != "ok"]
        if failed:
            return dict(failed=failed[0])

        def mean(test, quantity, confinement=None):
            return float(np.mean([r["record"][RECORD_KEYS[quantity]] for p, runs in by_point.items()
                                  if p.test == test and confinement in (None, p.confinement_mpa)
                                  for r in runs]))

        tests = {p.test for p in by_point}
        out = {}
        if "ucs" in tests:
            out["ucs"] = mean("ucs", "peak_stress")
            out["youngs_modulus"] = mean("ucs", "youngs_modulus")
        if "brazilian" in tests:
            out["tensile_strength"] = mean("brazilian", "tensile_strength")
            out["brazilian_platen_failures"] = sum(
                r["record"].get("central_cracks_at_peak", 1) == 0
                for p, runs in by_point.items() if p.test == "brazilian" for r in runs)
        if "triaxial" in tests and "ucs" in tests:
            s3 = [0.0] + list(self.confs)
            s1 = [out["ucs"]] + [mean("triaxial", "peak_stress", c) for c in self.confs]
            out["peak_stress"] = dict(zip(s3, s1))
            out["cohesion"], out["friction_angle"], _, _ = mohr_coulomb(s3, s1)
        return out

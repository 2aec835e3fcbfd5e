"""The settings that measure an effect's signatures, and the coordinate each
of its parameters is sized in.

A signature is a secant: the model's change from the effect's off-value to a
trial setting, per unit of the parameter. The loop extrapolates it (the
diagnosis' implied sizes, improve's Jacobian), so it measures a parameter in
the coordinate its response is nearest linear in: the value itself, or, for
a ratio whose compliance adds (LOG_SIZED), its logarithm. On the quick
quartz schist (two packings, `benchmarks/foliation_stiffness_reach.py`)
E(30 deg) / E(0 deg) falls 0.12 as the foliation shear ratio goes from 1 to
0.3 and another 0.31 from 0.3 to 0.05: per unit of the ratio the second
slope is 7 times the first, per unit of its logarithm 1.8 times: a secant in
the value, from 1 to the trial 0.525, underrates how far a lower ratio moves
the model.
"""
import math

import numpy as np

from dem_core.effects import get

LOG_SIZED = {("foliation_stiffness", "shear_ratio")}


def is_log(effect_name, name):
    return (effect_name, name) in LOG_SIZED


def coordinate(effect_name, p, value):
    """Parameter ``p``'s ``value`` in the coordinate it is sized in."""
    return math.log(value) if is_log(effect_name, p.name) else float(value)


def value_at(effect_name, p, x):
    """The parameter's value at coordinate ``x``."""
    return math.exp(x) if is_log(effect_name, p.name) else float(x)


def per_coordinate(effect_name, name, value):
    """d value / d coordinate at ``value``: a coordinate's standard error
    times this is the value's (to first order)."""
    return abs(value) if is_log(effect_name, name) else 1.0


def row_unit(row, j):
    """d value / d coordinate of parameter ``j`` of a diagnosis' ranking
    ``row`` at its implied value (at its off-value where it has none; 1 for a
    row without parameters)."""
    if "parameters" not in row or not is_log(row["effect"], row["parameters"][j]["name"]):
        return 1.0
    value = row["parameters"][j]["implied_value"]
    if not math.isfinite(value):
        value = get(row["effect"]).parameters[j].default
    return per_coordinate(row["effect"], row["parameters"][j]["name"], value)


def bounds(effect_name, p):
    """The parameter's allowed range as changes of its coordinate from the
    off-value."""
    off = coordinate(effect_name, p, p.default)
    return (coordinate(effect_name, p, p.lo) - off, coordinate(effect_name, p, p.hi) - off)


def implied(effect_name, p, change, se):
    """(value, its standard error) of a change ``change`` +- ``se`` of the
    coordinate from the off-value."""
    if not math.isfinite(change):
        return p.default + change, se
    value = value_at(effect_name, p, coordinate(effect_name, p, p.default) + change)
    return value, se * per_coordinate(effect_name, p.name, value)


def trial_values(effect):
    """{parameter name: value} each parameter is moved to, one at a time, to
    measure its signature: halfway from its off-value to the farther bound."""
    out = {}
    for p in effect.parameters:
        far = p.lo if abs(p.lo - p.default) > abs(p.hi - p.default) else p.hi
        out[p.name] = p.default + 0.5 * (far - p.default)
    return out


def trial_settings(effect):
    """[(parameter, {settings})]: the effect's setting that measures each
    parameter's signature. The first parameter switches the effect on; each
    further one moves from there (weak_bedding's joint friction acts only
    once its strength ratio is below 1), so its signature is the difference
    from the first's setting."""
    trial = trial_values(effect)
    first = effect.parameters[0].name
    return [(p, {first: trial[first], p.name: trial[p.name]}) for p in effect.parameters]


def trial_step(effect_name, p, values):
    """How far a trial setting ``values`` moves parameter ``p``'s coordinate
    from its off-value."""
    return coordinate(effect_name, p, values[p.name]) - coordinate(effect_name, p, p.default)


def label(effect_name, k, p):
    """The variant name of the effect's k-th trial setting."""
    return f"effect:{effect_name}" if k == 0 else f"effect:{effect_name}:{p.name}"


def signatures(out, base, effect_name, settings):
    """(n, q) d model / d coordinate of each parameter of one effect from its
    trial runs (``out``: {variant name: (means, ...)}, ``base``: the model's
    means without the effect)."""
    cols = []
    first = out[label(effect_name, 0, None)][0]
    for k, (p, values) in enumerate(settings):
        ref = base if k == 0 else first
        cols.append((out[label(effect_name, k, p)][0] - ref) / trial_step(effect_name, p, values))
    return np.column_stack(cols)

"""Engine throughput: particle-steps per second per core on a bonded, layered
54 x 108 mm specimen under platen loading (walls and crack logging on).

Usage: python benchmarks/throughput.py [--repeats 5] [--steps 2000] [--sizes 1.5k 6k 24k 100k]
       [--json]

Reported: median particle-steps/s over the repeats (sizes interleaved), and
the peak RSS growth per particle of each size measured in a process of its own.
"""
import argparse
import json
import multiprocessing as mp
import os
import platform
import statistics
import time

# radius scale -> about 1,500 / 6,000 / 24,000 / 100,000 discs at radii U(0.4, 0.6) mm x scale
SIZES = {"1.5k": 2.0, "6k": 1.0, "24k": 0.5, "100k": 0.25}


def _material():
    from pipeline.spec.microparameters import PAPER_TABLE3, to_material
    # the paper's Table 3 families, with platens as stiff as the mica
    return to_material(dict(PAPER_TABLE3, platen_emod_gpa=7.3))


def _loaded_specimen(packing, material):
    from dem_core.lab.loading import add_platens
    from dem_core.specimen import Layering, build_specimen
    sim = build_specimen(packing, material, Layering(30.0))
    add_platens(sim)
    sim.set_wall_velocity("top", (0.0, -0.05))
    sim.set_wall_velocity("bottom", (0.0, 0.05))
    return sim


def _status_bytes(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f"{field} not in /proc/self/status")


def _memory_probe(scale, steps, queue):
    """Peak RSS growth per disc of one size, in a process of its own."""
    from dem_core import genesis
    material = _material()
    warm = genesis.rectangle(0.02, 0.02, 1e-3, 1.5e-3, seed=0)      # compile everything
    _loaded_specimen(warm, material).run(200)
    with open("/proc/self/clear_refs", "w") as f:   # reset the peak left by compiling
        f.write("5")
    base = _status_bytes("VmRSS")
    packing = genesis.rectangle(0.054, 0.108, 0.4e-3 * scale, 0.6e-3 * scale, seed=1)
    sim = _loaded_specimen(packing, material)
    sim.run(steps)
    peak = _status_bytes("VmHWM")
    state = sum(v.nbytes for v in vars(sim).values() if hasattr(v, "nbytes"))
    state += sum(v.nbytes for v in vars(sim.fj).values())
    state += sum(v.nbytes for v in vars(sim.walls).values() if hasattr(v, "nbytes"))
    queue.put(((peak - base) / packing.n, state / packing.n))


def _memory(scale, steps):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_memory_probe, args=(scale, steps, q))
    p.start()
    out = q.get()
    p.join()
    return out


def _throughput(steps, repeats, sizes):
    """Median particle-steps/s per size; sizes are interleaved within each
    repeat so that machine noise falls on all sizes alike."""
    from dem_core import genesis
    material = _material()
    packings = {name: genesis.rectangle(0.054, 0.108, 0.4e-3 * s, 0.6e-3 * s, seed=1)
                for name, s in SIZES.items() if name in sizes}
    warm = genesis.rectangle(0.02, 0.02, 1e-3, 1.5e-3, seed=0)
    _loaded_specimen(warm, material).run(100)                         # compile
    rates = {name: [] for name in packings}
    contacts, cracks = {}, {}
    for _ in range(repeats):
        for name, packing in packings.items():
            sim = _loaded_specimen(packing, material)
            sim.run(1000)                      # past the platen contact transient
            t0 = time.perf_counter()
            sim.run(steps)
            rates[name].append(packing.n * steps / (time.perf_counter() - t0))
            contacts[name], cracks[name] = len(sim.fj), sim.n_cracks
    return {name: dict(particles=packings[name].n, contacts=contacts[name], steps=steps,
                       repeats=repeats, particle_steps_per_s=statistics.median(r),
                       min_rate=min(r), max_rate=max(r), cracks=cracks[name])
            for name, r in rates.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--sizes", nargs="+", choices=list(SIZES), default=list(SIZES),
                    help="specimen sizes (100k packs for several minutes)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cases = _throughput(args.steps, args.repeats, args.sizes)
    for name, c in cases.items():
        c["bytes_per_particle"], c["state_bytes_per_particle"] = _memory(SIZES[name], 500)
        print(f"{name:>5}: {c['particles']:6d} discs {c['contacts']:6d} flat joints  "
              f"{c['particle_steps_per_s']:.3e} particle-steps/s (median of {c['repeats']}, "
              f"range {c['min_rate']:.2e}-{c['max_rate']:.2e})  "
              f"{c['bytes_per_particle']:.0f} B/particle peak RSS, "
              f"{c['state_bytes_per_particle']:.0f} B/particle state", flush=True)
    per_step_cost = [1.0 / c["particle_steps_per_s"] for c in cases.values()]
    flatness = max(per_step_cost) / min(per_step_cost) - 1.0
    print(f"cost per particle-step varies by {100 * flatness:.1f} % from {list(cases)[0]} to "
          f"{list(cases)[-1]} discs")
    if args.json:
        six = cases.get("6k", {})
        print(json.dumps(dict(particle_steps_per_s=six.get("particle_steps_per_s"),
                              bytes_per_particle=six.get("bytes_per_particle"),
                              cost_variation=flatness, cases=cases,
                              machine=f"{platform.processor() or platform.machine()}, "
                                      f"{os.cpu_count()} cores, 1 core used")))


if __name__ == "__main__":
    main()

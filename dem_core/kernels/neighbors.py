"""Cell-list pair search and the linear-contact candidate (Verlet) list."""
import numpy as np

from dem_core.jit import jit, jit_inline


@jit
def _bin(pos, cell):
    n = pos.shape[0]
    xmin = pos[0, 0]
    ymin = pos[0, 1]
    xmax = xmin
    ymax = ymin
    for i in range(n):
        xmin = min(xmin, pos[i, 0])
        xmax = max(xmax, pos[i, 0])
        ymin = min(ymin, pos[i, 1])
        ymax = max(ymax, pos[i, 1])
    # a few runaway fragments must not make the grid huge: grow cells instead
    while ((xmax - xmin) / cell + 1.0) * ((ymax - ymin) / cell + 1.0) > 4.0 * n + 16.0:
        cell *= 2.0
    ncx = int((xmax - xmin) / cell) + 1
    ncy = int((ymax - ymin) / cell) + 1
    head = np.full(ncx * ncy, -1, np.int64)
    nxt = np.empty(n, np.int64)
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    for i in range(n - 1, -1, -1):
        a = min(int((pos[i, 0] - xmin) / cell), ncx - 1)
        b = min(int((pos[i, 1] - ymin) / cell), ncy - 1)
        cx[i] = a
        cy[i] = b
        k = b * ncx + a
        nxt[i] = head[k]
        head[k] = i
    return head, nxt, cx, cy, ncx, ncy


@jit
def find_pairs(pos, rad, reach):
    """All pairs i < j whose surface gap is below ``reach``, sorted by (i, j)."""
    n = pos.shape[0]
    if n < 2:
        return np.empty(0, np.int32), np.empty(0, np.int32)
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, rad[i])
    head, nxt, cx, cy, ncx, ncy = _bin(pos, 2.0 * rmax + max(reach, 0.0))
    count = np.zeros(n + 1, np.int64)
    for sweep in range(2):
        if sweep == 1:
            for i in range(n):
                count[i + 1] += count[i]
            pi = np.empty(count[n], np.int32)
            pj = np.empty(count[n], np.int32)
        for i in range(n):
            k0 = count[i] if sweep == 1 else 0
            k = k0
            for b in range(max(cy[i] - 1, 0), min(cy[i] + 2, ncy)):
                for a in range(max(cx[i] - 1, 0), min(cx[i] + 2, ncx)):
                    j = head[b * ncx + a]
                    while j >= 0:
                        if j > i:
                            dx = pos[j, 0] - pos[i, 0]
                            dy = pos[j, 1] - pos[i, 1]
                            lim = rad[i] + rad[j] + reach
                            if dx * dx + dy * dy < lim * lim:
                                if sweep == 1:
                                    # insertion keeps each row sorted by j
                                    m = k
                                    while m > k0 and pj[m - 1] > j:
                                        pj[m] = pj[m - 1]
                                        m -= 1
                                    pj[m] = j
                                    pi[k] = i
                                k += 1
                        j = nxt[j]
            if sweep == 0:
                count[i + 1] = k - k0
    return pi, pj


@jit
def row_starts(rows, n):
    """CSR offsets of a list sorted by its row index."""
    start = np.zeros(n + 1, np.int64)
    for k in range(rows.shape[0]):
        start[rows[k] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    return start


@jit
def _find(start, cols, i, j):
    for k in range(start[i], start[i + 1]):
        if cols[k] == j:
            return k
    return -1


@jit_inline
def pair_stiffness(ri, rj, li, lj, f, emod, kratio, interface_cn, interface_cs):
    """Normal and shear stiffness per unit area [Pa/m] of a contact of discs
    of radii ``ri``, ``rj``, labels ``li``, ``lj`` and family ``f``: the two
    half discs in series (E* per mineral label), plus the interface's own
    compliance where the pair crosses one (zero within a mineral)."""
    cn = ri / emod[li] + rj / emod[lj] + interface_cn[f]
    cs = ri * kratio[li] / emod[li] + rj * kratio[lj] / emod[lj] + interface_cs[f]
    return 1.0 / cn, 1.0 / cs


@jit
def pair_stiffnesses(rad, label, pi, pj, family, emod, kratio, interface_cn, interface_cs):
    """pair_stiffness of every pair (pi[k], pj[k]) [Pa/m]."""
    kn = np.empty(pi.shape[0])
    ks = np.empty(pi.shape[0])
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        kn[k], ks[k] = pair_stiffness(rad[i], rad[j], label[i], label[j], family[k], emod,
                                      kratio, interface_cn, interface_cs)
    return kn, ks


@jit
def linear_candidates(pos, rad, label, skin, fj_start, fj_j, fj_active,
                      old_i, old_j, old_fs, emod, kratio, interface_cn, interface_cs, fam_mu):
    """Pairs within ``skin`` that have no active flat joint, with their linear
    stiffness (pair_stiffness over the contact width) and the shear force they
    carried in the previous list."""
    n = pos.shape[0]
    pi, pj = find_pairs(pos, rad, skin)
    keep = np.ones(pi.shape[0], np.bool_)
    m = 0
    for k in range(pi.shape[0]):
        c = _find(fj_start, fj_j, pi[k], pj[k])
        if c >= 0 and fj_active[c] != 0:
            keep[k] = False
        else:
            m += 1
    li = np.empty(m, np.int32)
    lj = np.empty(m, np.int32)
    kn = np.empty(m)
    ks = np.empty(m)
    mu = np.empty(m)
    fs = np.zeros(m)
    old_start = row_starts(old_i, n)
    q = 0
    for k in range(pi.shape[0]):
        if not keep[k]:
            continue
        i = pi[k]
        j = pj[k]
        li[q] = i
        lj[q] = j
        f = contact_family(label[i], label[j])
        # PFC deformability: k_n = A E* / L with A = 2 min(R) (unit thickness)
        kn_a, ks_a = pair_stiffness(rad[i], rad[j], label[i], label[j], f, emod, kratio,
                                    interface_cn, interface_cs)
        area = 2.0 * min(rad[i], rad[j])
        kn[q] = kn_a * area
        ks[q] = ks_a * area
        mu[q] = fam_mu[f]
        o = _find(old_start, old_j, i, j)
        if o >= 0:
            fs[q] = old_fs[o]
        q += 1
    return li, lj, kn, ks, mu, fs


@jit
def contact_family(a, b):
    """0 = mica-mica, 1 = quartz-quartz, 2 = mica-quartz (labels 0 mica, 1 quartz)."""
    if a == b:
        return a
    return 2

"""Random sequential placement of non-overlapping discs (genesis seed state)."""
import numpy as np

from dem_core.jit import jit


@jit
def place_discs(rad, pos, n_placed, candidates, width, height, cell):
    """Place discs n_placed, n_placed + 1, ... each at the first unused
    candidate point (in order) where it overlaps no placed disc and fits in the
    box. ``candidates`` is an (m, 2) array of uniform points in [0, 1)^2.
    Fills ``pos`` in place and returns the new number of placed discs, which is
    short of len(rad) when the candidates run out (call again with more)."""
    n = rad.shape[0]
    ncx = int(width / cell) + 1
    ncy = int(height / cell) + 1
    head = np.full(ncx * ncy, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    for k in range(n_placed):
        c = int(pos[k, 1] / cell) * ncx + int(pos[k, 0] / cell)
        nxt[k] = head[c]
        head[c] = k
    q = 0
    for k in range(n_placed, n):
        r = rad[k]
        placed = False
        while q < candidates.shape[0] and not placed:
            x = r + candidates[q, 0] * (width - 2.0 * r)
            y = r + candidates[q, 1] * (height - 2.0 * r)
            q += 1
            a = int(x / cell)
            b = int(y / cell)
            ok = True
            for bb in range(max(b - 1, 0), min(b + 2, ncy)):
                for aa in range(max(a - 1, 0), min(a + 2, ncx)):
                    j = head[bb * ncx + aa]
                    while j >= 0 and ok:
                        dx = pos[j, 0] - x
                        dy = pos[j, 1] - y
                        lim = r + rad[j]
                        if dx * dx + dy * dy < lim * lim:
                            ok = False
                        j = nxt[j]
            if ok:
                pos[k, 0] = x
                pos[k, 1] = y
                c = b * ncx + a
                nxt[k] = head[c]
                head[c] = k
                placed = True
        if not placed:
            return k
    return n

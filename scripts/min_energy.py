#!/usr/bin/env python3
# `python3 scripts/min_energy.py`: the least pushing energy of the friction task, quoted in
# docs/results.md (the paper's grid, energy budgets). Dijkstra on a 1 cm grid with moves of up to
# 3 cells each way (32 directions), so within a little of the continuous minimum; mu_bar matches
# Floor::mean_mu for an unturned box.
# Minimum pushing energy E = integral of mu_bar(y) m g ds over box-centre paths from (-1.2,-0.4) to the
# goal region (x > 1.2, y > 0.4), pure translation, mu_bar = footprint-averaged mu (two bands at y = 0).
import heapq, math
h = 0.4529 / 2; mg = 10 * 9.8
def mu(y):
    if y <= -h: return 0.2
    if y >= h: return 0.8
    return 0.2 + 0.6 * (y + h) / (2 * h)
d = 0.01
xs = [round(-1.3 + i * d, 4) for i in range(int(2.7 / d) + 1)]
ys = [round(-1.0 + j * d, 4) for j in range(int(1.5 / d) + 1)]
moves = [(a, b) for a in range(-3, 4) for b in range(-3, 4) if (a, b) != (0, 0) and math.gcd(abs(a), abs(b)) == 1]
start = (xs.index(-1.2), ys.index(-0.4))
dist = {start: 0.0}; pq = [(0.0, start)]
while pq:
    e, (i, j) = heapq.heappop(pq)
    if e > dist[(i, j)]: continue
    if xs[i] > 1.2 and ys[j] > 0.4:
        print(f"minimum E {e:.1f} J, end at ({xs[i]}, {ys[j]})"); break
    for a, b in moves:
        ni, nj = i + a, j + b
        if not (0 <= ni < len(xs) and 0 <= nj < len(ys)): continue
        # midpoint rule along the segment
        y0, y1 = ys[j], ys[nj]; L = math.hypot(a * d, b * d)
        c = sum(mu(y0 + (y1 - y0) * (k + 0.5) / 8) for k in range(8)) / 8 * mg * L
        if e + c < dist.get((ni, nj), 1e18):
            dist[(ni, nj)] = e + c; heapq.heappush(pq, (e + c, (ni, nj)))

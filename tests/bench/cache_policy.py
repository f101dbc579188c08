#!/usr/bin/env python3
"""Page replacement policies on the page-access traces of sculpting: why
the store's cache is CLOCK.

Traces follow the session benchmark (bench_session.c) on the 121^3 mesh
with 8^3-coefficient pages: a 5^3 brush touches the pages of its
coefficients; strokes sweep (two coefficients a step, turning at random)
or jump at random, and a sculptor goes back over a region (a stroke
repeated 3 times). Capacities are in pages (pages are of similar size).
Prints misses per policy; the cost that differs is then the bookkeeping
on a hit (CLOCK: set a bit; LRU: relink a list node under the lock).

    python3 tests/bench/cache_policy.py
"""
import random
from collections import OrderedDict

N, B = 121, 8
P = (N + B - 1) // B


def brush_pages(at):
    pages = set()
    for i in range(at[0], at[0] + 5):
        for j in range(at[1], at[1] + 5):
            for k in range(at[2], at[2] + 5):
                pages.add(((i // B) * P + j // B) * P + k // B)
    return sorted(pages)


def stroke(rng, n, kind):
    at, d = [N // 2] * 3, [2, 0, 0]
    out = []
    for _ in range(n):
        if kind == "jump":
            at = [rng.randrange(4, N - 9) for _ in range(3)]
        else:
            if rng.random() < 0.2:
                d = [0, 0, 0]
                d[rng.randrange(3)] = rng.choice((-2, 2))
            for a in range(3):
                at[a] += d[a]
                if not 4 <= at[a] <= N - 9:
                    d[a] = -d[a]
                    at[a] += 2 * d[a]
        out.extend(brush_pages(at))
    return out


def lru(trace, cap):
    c, miss = OrderedDict(), 0
    for p in trace:
        if p in c:
            c.move_to_end(p)
        else:
            miss += 1
            c[p] = 1
            if len(c) > cap:
                c.popitem(last=False)
    return miss


def clock(trace, cap):
    ring, ref, where, hand, miss = [], [], {}, 0, 0
    for p in trace:
        if p in where:
            ref[where[p]] = 1
            continue
        miss += 1
        if len(ring) < cap:
            where[p] = len(ring)
            ring.append(p)
            ref.append(0)
            continue
        while ref[hand]:
            ref[hand] = 0
            hand = (hand + 1) % cap
        del where[ring[hand]]
        ring[hand], ref[hand], where[p] = p, 0, hand
        hand = (hand + 1) % cap
    return miss


def fifo(trace, cap):
    from collections import deque
    q, s, miss = deque(), set(), 0
    for p in trace:
        if p in s:
            continue
        miss += 1
        q.append(p)
        s.add(p)
        if len(q) > cap:
            s.discard(q.popleft())
    return miss


def main():
    rng = random.Random(1)
    sweep = stroke(rng, 200, "sweep")
    traces = {
        "sweeping stroke": sweep,
        "same stroke 3 times": sweep * 3,
        "random jumps": stroke(rng, 200, "jump"),
        "sweeps + jumps mixed": sum((stroke(rng, 20, "sweep" if t % 2 else "jump")
                                     for t in range(10)), []),
    }
    print("pages of 8^3 coefficients, 121^3 mesh: %d pages; a 5^3 brush touches 1..8" % P ** 3)
    print("%-22s %6s %8s | %8s %8s %8s" % ("trace", "pages", "capacity", "LRU", "CLOCK", "FIFO"))
    for name, t in traces.items():
        for cap in (8, 32, 128):
            print("%-22s %6d %8d | %8d %8d %8d" % (name, len(t), cap, lru(t, cap), clock(t, cap),
                                                   fifo(t, cap)))


if __name__ == "__main__":
    main()

"""Orthogonal wires in the channel between two layers: a vertical track for each net, and
the junction dots where its pieces meet.

Tracks are ordered so that a net's stubs cross few other nets' vertical pieces and never run
along another net's stub at one height; nets whose vertical pieces do not overlap share a
track. Lengths in millimetres, y pointing down.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

Point = tuple[float, float]
#: the two sides of a channel, each a list of (node, port, height) where a net's stubs end
Channel = dict[int, list[list[tuple[object, str | None, float]]]]

TRACK_PITCH = 2.5  # between two vertical tracks of a channel
MIN_CHANNEL = 7.0
CLEARANCE = 2.5  # between two vertical pieces sharing a track


def channel_width(tracks: dict[int, int]) -> float:
    """Width of a channel with these tracks."""
    return max(MIN_CHANNEL, (max(tracks.values(), default=-1) + 2) * TRACK_PITCH)


def assign_tracks(channel: Channel) -> dict[int, int]:
    """A track index for each net that needs a vertical piece, ordered for few crossings."""
    need = [net for net, (lefts, rights) in channel.items()
            if not (len(lefts) == 1 and len(rights) == 1 and abs(lefts[0][2] - rights[0][2]) < 1e-6)]
    if not need:
        return {}
    span = {n: (min(e[2] for e in sum(channel[n], [])), max(e[2] for e in sum(channel[n], [])))
            for n in need}
    left_ys = {n: [e[2] for e in channel[n][0]] for n in need}
    right_ys = {n: [e[2] for e in channel[n][1]] for n in need}

    def inside(ys: list[float], s: tuple[float, float]) -> int:
        return sum(1 for v in ys if s[0] - 1e-6 <= v <= s[1] + 1e-6)

    def cost(a: int, b: int) -> float:
        """Cost of a's track left of b's: stubs crossing trunks, and runs along each other."""
        along = sum(1 for v in left_ys[b] for w in right_ys[a] if abs(v - w) < 1e-6)
        return inside(left_ys[b], span[a]) + inside(right_ys[a], span[b]) + 1000 * along

    order = sorted(need, key=lambda n: (np.mean(left_ys[n] or [0]) - np.mean(right_ys[n] or [0]),
                                        span[n][0]))
    improved = True
    while improved:
        improved = False
        for k in range(len(order) - 1):
            a, b = order[k], order[k + 1]
            if cost(b, a) < cost(a, b):
                order[k], order[k + 1] = b, a
                improved = True
    # nets whose vertical pieces do not overlap share a track, in that order left to right
    track: dict[int, int] = {}
    for k, net in enumerate(order):
        lo, hi = span[net]
        track[net] = 1 + max((track[b] for b in order[:k]
                              if span[b][0] <= hi + CLEARANCE and lo <= span[b][1] + CLEARANCE),
                             default=-1)
    return track


def junctions(segments: list[tuple[Point, Point]]) -> list[Point]:
    """Points where three or more wire ends of one net meet (a T counts its through line)."""
    def key(p: Point) -> tuple[float, float]:
        return round(p[0], 6), round(p[1], 6)

    degree: dict[tuple[float, float], int] = defaultdict(int)
    for a, b in segments:
        degree[key(a)] += 1
        degree[key(b)] += 1
    for p in list(degree):
        for a, b in segments:
            if key(a) != p and key(b) != p and _on_segment(p, a, b):
                degree[p] += 2
    return [p for p, d in degree.items() if d >= 3]


def _on_segment(p: Point, a: Point, b: Point) -> bool:
    (x, y), (x1, y1), (x2, y2) = p, a, b
    if abs(x1 - x2) < 1e-6:
        return abs(x - x1) < 1e-6 and min(y1, y2) - 1e-6 <= y <= max(y1, y2) + 1e-6
    return abs(y - y1) < 1e-6 and abs(y1 - y2) < 1e-6 and min(x1, x2) - 1e-6 <= x <= max(x1, x2) + 1e-6

"""The exact dynamic program over (node, last node left), docs/design/algorithms.md §5.

It minimises (CWPD, moves) lexicographically: among walks of equal CWPD the one with fewer
moves wins, so a stroke that rests on a node is matched by waiting there, not by an
out-and-back of the same CWPD. Each state holds the key (``MOVE_BITS``) of its best walk so
far. A state at (slot k ≥ 1, node v) coming from u either waits (keeps its key) or is
entered from the best state at u (the least key, ties to the lowest slot) with one more
move; waiting wins ties. A resting state can only wait. Then every state adds the key of the
distance from the sample to its segment. The plain-Python version (small graphs: a list of
keys over the grid) and the numpy version do the same arithmetic with the same ties, so they
return the same walk.

>>> from planner.roadmap import Roadmap
>>> from planner.planning.ts import TransitionSystem
>>> ts = TransitionSystem.from_roadmap(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
...     {"id": "b", "x": 2, "y": 0}], "edges": [{"u": "a", "v": "b"}]}))
>>> _exact(_Graph(ts, 0), np.array([(0, 0), (0.2, 0.1), (1.9, 0.1), (2, 0)]), 1)[1]
[0, 1, 1, 1]
"""

from __future__ import annotations

import math
from typing import Iterator, Sequence

import numpy as np

from planner.sketch.grid import UNREACHED, _cwpd_of, _Graph, _Keys, _keys_of

def _start_values(graph: _Graph) -> _Keys:
    """Before any move only the resting state at the start is reached, at cost 0 (sample 0)."""
    if graph.small:
        keys = [UNREACHED] * (graph.k * graph.m)
        keys[graph.start] = 0
        return keys
    return np.full((graph.k - 1) * graph.m, UNREACHED, dtype=np.int64), 0


def _exact_step(graph: _Graph, keys: tuple[np.ndarray, int],
                cost: np.ndarray) -> tuple[tuple[np.ndarray, int], tuple[bytes, bytes, bool]]:
    """One sample on the numpy layout (``cost``: the sample's cost keys): the new keys and
    back-pointers: ``waited`` bits per state, ``ties`` bits per state (set where the state has
    its node's least key), and whether resting at the start had the least key there."""
    values, rest = keys
    k, m, start = graph.k - 1, graph.m, graph.start
    mins, flags = graph._mins, graph._flags
    mins[-1] = UNREACHED
    np.minimum.reduce(values.reshape(k, m), axis=0, out=mins[:-1], initial=UNREACHED)
    ties = np.packbits(np.equal(values.reshape(k, m), mins[:-1], out=flags.reshape(k, m)),
                       bitorder="little").tobytes()
    rested = bool(rest <= mins[start])
    if rested:
        mins[start] = rest
    mins += 1
    new = np.take(mins, graph.moving_left, mode="clip")
    waited = np.packbits(np.less_equal(values, new, out=flags), bitorder="little").tobytes()
    np.minimum(values, new, out=new)
    new += np.take(cost, graph.moving_column, out=graph._cells, mode="clip")
    np.minimum(new, UNREACHED, out=new)
    return (new, min(rest + int(cost[graph.e]), UNREACHED)), (waited, ties, rested)


def _exact_step_small(graph: _Graph, keys: list[int], cost: list[int]) -> list[int]:
    """One sample on a list of keys (the back-pointers are recomputed from ``keys`` later)."""
    enter = [min(keys[column]) + 1 for column in graph.columns]
    new = [UNREACHED] * len(keys)
    for st, u, c in graph.moving:
        key = keys[st]
        if enter[u] < key:
            key = enter[u]
        new[st] = key + cost[c]
    new[graph.start] = keys[graph.start] + cost[graph.e]
    return new


def _key(graph: _Graph, keys: _Keys, state: int) -> int:
    if isinstance(keys, list):
        return keys[state]
    if state < graph.m:
        return keys[1] if state == graph.start else UNREACHED
    return int(keys[0][state - graph.m])


def _best_state(graph: _Graph, keys: _Keys, u: int) -> tuple[int, int]:
    """(least key, state) among the states at node ``u``; ties to the lowest slot."""
    if isinstance(keys, list):
        column = keys[u :: graph.m]
    else:
        column = [_key(graph, keys, u), *keys[0][u :: graph.m].tolist()]
    low = min(column)
    return low, column.index(low) * graph.m + u


def _previous_small(graph: _Graph, keys: list[int], state: int) -> int:
    """The state before ``state``, from the keys of the previous sample."""
    u = graph.left_list[state]
    if u == graph.m:
        return state
    low, arg = _best_state(graph, keys, u)
    return state if keys[state] <= low + 1 else arg


def _steps(graph: _Graph, keys: _Keys, samples: np.ndarray) -> Iterator[tuple[object, object]]:
    """The exact DP over ``samples``: yield (keys, row) after each one. A row is what
    backtracking needs: the previous keys (small graphs) or the back-pointers (numpy)."""
    if graph.small:
        for cost in _keys_of(graph.costs(samples)).tolist():
            row, keys = keys, _exact_step_small(graph, keys, cost)
            yield keys, row
    else:
        for cost in graph.cost_rows(samples, keys=True):
            keys, row = _exact_step(graph, keys, cost)
            yield keys, row


def _finish(graph: _Graph, keys: _Keys, end: int, sample: np.ndarray) -> tuple[int, int, int]:
    """The last sample, for the states at ``end`` only: (key, final state, its predecessor)."""
    states = graph.states_at(end)
    costs = graph.costs(sample.reshape(1, 2), [graph.column_list[st] for st in states])[0]
    result = (UNREACHED, end, end)
    for st, c in zip(states, _keys_of(costs).tolist()):
        previous, key = st, _key(graph, keys, st)
        u = graph.left_list[st]
        if u != graph.m:
            low, arg = _best_state(graph, keys, u)
            if low + 1 < key:
                previous, key = arg, low + 1
        if key + c < result[0]:
            result = (key + c, st, previous)
    return result


def _walk_back(graph: _Graph, final: int, previous: int, rows: Sequence[object]) -> list[int]:
    """The node indices of the walk that ends in state ``final`` after state ``previous``;
    ``rows`` are those of the samples in between, oldest first."""
    states = [final, previous]
    state, m = previous, graph.m
    if graph.small:
        for values in reversed(rows):
            state = _previous_small(graph, values, state)
            states.append(state)
    else:
        left, start = graph.left_list, graph.start
        for waited, ties, rested in reversed(rows):
            bit = state - m
            if bit >= 0 and not (waited[bit >> 3] >> (bit & 7)) & 1:
                u = left[state]
                if u == start and rested:
                    state = start
                else:
                    bit = u
                    while not (ties[bit >> 3] >> (bit & 7)) & 1:
                        bit += m
                    state = bit + m
            states.append(state)
    return [st % m for st in reversed(states)]


def _exact(graph: _Graph, samples: np.ndarray, end: int) -> tuple[float, list[int]]:
    """The BMP by the exact DP: (its CWPD, its node indices), or (inf, []) if there is none."""
    keys = _start_values(graph)
    rows = []
    for keys, row in _steps(graph, keys, samples[1:-1]):
        rows.append(row)
    key, final, previous = _finish(graph, keys, end, samples[-1])
    if key >= UNREACHED:
        return math.inf, []
    return _cwpd_of(key), _walk_back(graph, final, previous, rows)

"""Strongly connected components of a graph on ``0..n-1`` (Tarjan's algorithm, iterative).

>>> strongly_connected_components([[1], [0, 2], []])
[1, 1, 0]
"""

from __future__ import annotations

from typing import Sequence


def strongly_connected_components(succ: Sequence[Sequence[int]]) -> list[int]:
    """The component number of every node; components are numbered in reverse topological
    order of discovery from node 0 upwards (a component's successors have smaller numbers)."""
    n = len(succ)
    index = [-1] * n
    low = [0] * n
    comp = [-1] * n
    on_stack = [False] * n
    stack: list[int] = []
    counter = 0
    count = 0
    for root in range(n):
        if index[root] != -1:
            continue
        work = [(root, 0)]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            node, i = work[-1]
            if i < len(succ[node]):
                work[-1] = (node, i + 1)
                nxt = succ[node][i]
                if index[nxt] == -1:
                    index[nxt] = low[nxt] = counter
                    counter += 1
                    stack.append(nxt)
                    on_stack[nxt] = True
                    work.append((nxt, 0))
                elif on_stack[nxt]:
                    low[node] = min(low[node], index[nxt])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                while True:
                    member = stack.pop()
                    on_stack[member] = False
                    comp[member] = count
                    if member == node:
                        break
                count += 1
    return comp


def can_reach(succ: Sequence[Sequence[int]], marked: Sequence[bool]) -> list[bool]:
    """Which nodes can reach a marked node (a marked node included), by a backward search.

    >>> can_reach([[1], [], [0]], [False, True, False]), can_reach([[1], []], [True, False])
    ([True, True, True], [True, False])
    """
    pred: list[list[int]] = [[] for _ in succ]
    for u, targets in enumerate(succ):
        for v in targets:
            pred[v].append(u)
    good = list(marked)
    todo = [u for u, g in enumerate(good) if g]
    while todo:
        for p in pred[todo.pop()]:
            if not good[p]:
                good[p] = True
                todo.append(p)
    return good


def live(succ: Sequence[Sequence[int]], accepting: Sequence[bool]) -> list[bool]:
    """Which nodes can reach a cycle through an accepting node (a node on it included): the one
    test of "is there a reachable accepting cycle" (non-emptiness of a Büchi automaton, of a
    product, of an automaton reading a lasso word).

    >>> live([[1], [1], [0]], [False, True, False]), live([[1], []], [True, True])
    ([True, True, True], [False, False])
    """
    comp = strongly_connected_components(succ)
    cyclic = {comp[u] for u, targets in enumerate(succ) for v in targets if comp[v] == comp[u]}
    return can_reach(succ, [accepting[u] and comp[u] in cyclic for u in range(len(succ))])

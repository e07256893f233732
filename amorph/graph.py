"""Graphs of a robot's nodes, built on the host with numpy.

Index conventions (as in every model of amorph.models):
  * a robot has n real nodes, numbered in kinematic pre-order, node 0 the root; every parent has
    a smaller index than its children; `parents[0] == -1`.
  * a batch pads every robot to N >= n nodes; padded rows have mask False.
  * edges are directed pairs (sender, receiver) over real nodes; the undirected topologies list
    both directions and no self loops.
  * `adjacency[k, r, s]` is True when node s sends to node r in morphology k (rows receive).
"""

from __future__ import annotations

import numpy as np

TOPOLOGIES = ("morphology", "star", "line", "full", "none")
TREES = ("morphology", "star", "line")  # the topologies that `tree_parents` makes a tree of


def _check_topology(topology: str) -> None:
    if topology not in TOPOLOGIES:
        raise ValueError(f"unknown topology {topology!r}; choose one of {', '.join(TOPOLOGIES)}")


def tree_parents(parents: np.ndarray, topology: str) -> np.ndarray:
    """Parents of the tree that `topology` makes of a robot; a ValueError for a non-tree topology.

    morphology: the robot's own tree; star: every node hangs from the root; line: node i hangs
    from node i-1.
    """
    _check_topology(topology)
    n = len(parents)
    if topology == "morphology":
        return np.asarray(parents, dtype=np.int32)
    if topology == "star":
        return np.array([-1] + [0] * (n - 1), dtype=np.int32)
    if topology == "line":
        return np.arange(-1, n - 1, dtype=np.int32)
    raise ValueError(f"topology {topology!r} is not a tree (a tree model needs morphology, star or line)")


def edges(parents: np.ndarray, topology: str) -> np.ndarray:
    """[2, E] int32 (senders, receivers) of the undirected `topology`, both directions listed.

    'none' (no edges) is for models that need no graph; 'full' links every pair of nodes.
    """
    _check_topology(topology)
    n = len(parents)
    if topology == "none":
        return np.zeros((2, 0), dtype=np.int32)
    if topology == "full":
        s, r = np.nonzero(~np.eye(n, dtype=bool))
        return np.stack([s, r]).astype(np.int32)
    par = tree_parents(parents, topology)
    child = np.arange(1, n)
    one_way = np.stack([par[1:], child])
    return np.concatenate([one_way, one_way[::-1]], axis=1).astype(np.int32)


def adjacency(edge_list: np.ndarray, num_nodes: int) -> np.ndarray:
    """[N, N] bool, `adj[r, s]` True for every edge s -> r."""
    adj = np.zeros((num_nodes, num_nodes), dtype=bool)
    adj[edge_list[1], edge_list[0]] = True
    return adj


def padded(morphs, topology: str, max_nodes: int) -> dict[str, np.ndarray | None]:
    """Per-morphology padded arrays of `morphs` (objects with num_nodes, node_types, parents):
    adjacency [K, N, N] (rows receive), parents [K, N] (-1 on roots and padding; None unless the
    topology is a tree), node_types [K, N], mask [K, N]."""
    _check_topology(topology)
    k, n = len(morphs), max_nodes
    adj = np.zeros((k, n, n), bool)
    types = np.zeros((k, n), np.int32)
    parents = np.full((k, n), -1, np.int32)
    mask = np.zeros((k, n), bool)
    tree = topology in TREES
    for i, m in enumerate(morphs):
        r = m.num_nodes
        adj[i, :r, :r] = adjacency(edges(m.parents, topology), r)
        types[i, :r] = m.node_types
        mask[i, :r] = True
        if tree:
            parents[i, :r] = tree_parents(m.parents, topology)
    return {"adjacency": adj, "parents": parents if tree else None, "node_types": types, "mask": mask}

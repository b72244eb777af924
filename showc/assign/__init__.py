"""Optimal assignment of drones to targets on squared distance, with an optimality certificate.

Every drone i goes to one goal ``perm[i]`` (goals used at most once) so that the sum of squared
distances is minimal. The result carries dual potentials ``u`` (N,) and ``v`` (M,) in m^2 and
``certify`` checks them against *all* N x M pairs by brute force: with reduced costs
``c_ij - u_i - v_j >= 0`` everywhere and ``= 0`` on matched pairs the matching is optimal (LP
duality for the assignment polytope). The certificate is phrased as a lower bound on the optimum,
``sum_i min_j (c_ij - v_j) + sum_j v_j``, and the gap between the matching's cost and that bound.

Squared-distance costs are translation invariant for square problems (M == N): shifting either
cloud adds the same constant to every perfect matching. Both clouds are centred first, which keeps
the cost values small and well conditioned. For M > N only a common shift is allowed.

Solvers: up to ``DENSE_LIMIT`` drones dense ``linear_sum_assignment`` (exact), its duals recovered
by relaxation on the residual graph. Above, the plane structure of shows first (``lowrank``):
a rank-one cross term (a vertical formation and the ground grid) is solved by sorting, and a
flat cloud's problem in that plane's coordinates. Then coarse to fine: an evenly spread half of
the problem (every second point in kd-tree order) is solved first, and its potentials (which for
uniform clouds do not depend on the point count) seed the full problem. Each level keeps, per drone, the k goals with the smallest reduced cost
``c_ij - v_j`` and, per goal, the k best drones (an exact power-distance query on a kd tree whose
nodes bound ``v`` by a plane, so pruning stays tight however far the formations move), and runs
Jonker-Volgenant shortest augmenting paths (Dijkstra on reduced costs, compiled with numba) from
the warm-started potentials, the free drones taken in a fixed shuffled order (in the sampler's
spatial order the last searches cross the whole cloud to the last free goals). Where many goals
share a position once projected (a volume seen from the ground grid) each position is one column
holding as many drones as it has goals (``transport``). The duals are then checked against every goal through the same
tree; drones with a cheaper goal outside their candidates get it added and are re-augmented,
until no pair of all N x M beats the candidates. The result is exactly optimal; ``certify`` then
checks the potentials over all N x M pairs by brute force.

Modules, each importing only those above it:

- ``frame``: validation, the centred frame, pair costs and their scale.
- ``certificate``: ``certify``, ``Certificate``, ``c_transform`` and the rounding tolerances.
- ``kdtree``: the compiled power-distance kd tree and its exact k-nearest query ``power_knn``.
- ``augment``: the compiled indexed heap and shortest augmenting paths.
- ``candidates``: candidate edge sets chosen by reduced cost.
- ``dense``: scipy's exact matching and the recovery of its duals.
- ``lowrank``: rank-one problems by sorting, and the flat cloud's plane.
- ``sparse``: augmenting paths on a candidate graph grown until no pair beats it.
- ``transport``: goals that share a position (a projected volume) as one column holding several.
- ``solve``: ``assign``, ``Assignment`` and the coarse-to-fine driver.
"""

from __future__ import annotations

from showc.assign.certificate import Certificate, c_transform, certify
from showc.assign.solve import DENSE_LIMIT, Assignment, assign

__all__ = ["DENSE_LIMIT", "Assignment", "Certificate", "assign", "c_transform", "certify"]

"""The searches and the plan (E-LTLvis report, §"LTL Path Planning" and §"Planning with sketches").

One concept a module: ``ts`` (the roadmap as a transition system), ``product`` (the product with
the Büchi automaton), ``laps`` (lap relations of the generalised automaton), ``exact`` (the exact
cheapest run, docs/design/exact-lasso.md) with ``tour_bound`` (its Held–Karp bound),
``walk_reader`` (which (node, state) pairs a roadmap walk keeps live), ``paths`` (shortest-path
trees), ``plan`` (the plan, the classic objective, no-plan reasons), ``extended`` (planning with
sketches), ``mission`` (:func:`~planner.planning.mission.plan_mission`, the one place that
chooses a planner), ``events`` and ``replan`` (a live run's events and the one replanning
function, docs/live.md).
"""

"""The planner: everything that decides (E-LTLvis report, §"LTL Path Planning" onwards).

Pure Python + numpy. No interface, no physics. Sub-modules, one concept each:
``ltl`` (formulas), ``buchi`` (LTL to Büchi), ``roadmap`` (the roadmap file), ``ts`` (the
transition system view), ``product``, ``plan``, ``sketch``, ``extended``, ``ltlvis``, ``maps``.
"""

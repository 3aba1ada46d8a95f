"""E-LTLvis Web: the browser interface (viser), its session model, and the ``eltlvis`` command."""

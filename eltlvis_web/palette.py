"""The colours of everything drawn, one set for the browser and the exported picture.

The browser's legend and the picture's legend list the same :data:`LEGEND` entries, so a
student who learns "gold band = best matching path" on screen reads the picture the same way
(docs/interface.md, "Layers and legend").

>>> LEGEND["bmp"]
('band', (255, 190, 0), 'best matching path')
>>> hex_colour(SUFFIX)
'#c800a0'
"""

from __future__ import annotations

RGB = tuple[int, int, int]

NODE: RGB = (25, 25, 25)
EDGE: RGB = (150, 150, 150)
STROKE: RGB = (110, 60, 170)
SAMPLE: RGB = (20, 90, 230)
BMP: RGB = (255, 190, 0)
PREFIX: RGB = (235, 100, 0)
SUFFIX: RGB = (200, 0, 160)
TRAIL: RGB = (0, 150, 170)
GREEN: RGB = (40, 160, 60)
RED: RGB = (210, 40, 40)
INK: RGB = (30, 30, 30)
PAPER: RGB = (255, 255, 255)

SELECTED: RGB = (30, 170, 60)
"""The roadmap node selected in Roadmap mode (browser only)."""
NEIGHBOUR: RGB = (220, 50, 50)
"""Its neighbours (browser only)."""
LIVE: RGB = (255, 215, 90)
"""The best matching path of the stroke being drawn (browser only)."""
ROBOT: RGB = (0, 110, 125)
"""The robot's body (a darker shade of the trail)."""
DOOR: RGB = (220, 30, 30)
"""A closed door across a roadmap edge during a live run (browser only)."""
BOX: RGB = (140, 90, 40)
"""A box dropped during a live run (browser only)."""
TEAM: tuple[RGB, ...] = ((31, 119, 180), (140, 86, 75), (23, 160, 180), (150, 150, 20), (148, 103, 189),
                         (227, 119, 194), (90, 90, 90))
"""One colour per robot of a team, in the order the robots were placed (then again)."""

LEGEND: dict[str, tuple[str, RGB, str]] = {
    "node": ("disc", NODE, "roadmap node (ringed: start)"),
    "edge": ("line", EDGE, "roadmap edge"),
    "breach": ("line", RED, "breaks the clearance (why beside it)"),
    "stroke": ("line", STROKE, "sketch stroke"),
    "sample": ("dot", SAMPLE, "samples p^0"),
    "bmp": ("band", BMP, "best matching path"),
    "visit": ("disc", GREEN, "LTLvis node: visit (green)"),
    "avoid": ("disc", RED, "LTLvis node: avoid (red)"),
    "spec_edge": ("arrow", INK, "LTLvis edge: operators, [BO1]"),
    "prefix": ("arrow", PREFIX, "plan prefix"),
    "suffix": ("arrow", SUFFIX, "plan suffix (repeats)"),
    "trail": ("line", TRAIL, "robot trail, final pose"),
}
"""Each kind of drawn thing: (swatch shape, colour, what it is)."""


def hex_colour(rgb: RGB) -> str:
    """``#rrggbb`` for HTML."""
    return "#" + "".join(f"{c:02x}" for c in rgb)

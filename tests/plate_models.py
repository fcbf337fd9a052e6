"""The quarter plate with a hole under tension (examples/plate_hole_tension.toml) as
model-file text, with the sizes and values each FE test needs."""

PLATE = """\
[model]
name = "plate"

[[subarea]]
shape = "notched_rectangle"
size = [5.0, 5.0]
origin = [0.0, 0.0]
notch_radii = [1.0, 1.0]
notch_x = 0.0
divisions = [{divisions}, {divisions}, {divisions}]
grading = 1.3
{subarea_extra}
[material]
E = {E}
nu = 0.3
plane = "stress"

[[support]]
set = "left"
symmetry = true

[[support]]
set = "top"
symmetry = true

[[load]]
type = "traction"
set = "right"
value = [{load}, 0.0]
"""


def plate_toml(divisions: int = 8, E: float = 1000.0, load: float = 10.0,
               subarea_extra: str = "") -> str:
    """The model text; `subarea_extra` holds more lines of the subarea table."""
    if subarea_extra and not subarea_extra.endswith("\n"):
        subarea_extra += "\n"
    return PLATE.format(divisions=divisions, E=E, load=load, subarea_extra=subarea_extra)

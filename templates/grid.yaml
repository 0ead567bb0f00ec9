# A modular-grid run: pins in the holes of a grid plate, one sliding clamp, the joints as the freedom; no drilling.
# fixturegen production run. Run it with:   fixturegen run production.yaml
#
# For shops that own a modular grid plate (8 mm holes on a 25 mm grid, or a
# welding table): each part is posed, moved and its joints opened or closed
# within a limit, so that n + 2 pins standing in grid holes touch it, and a
# sliding clamp mounted anywhere on the plate pushes it against them
# (docs/grid.md). PART.grid.dxf is the setup at 1:1 (holes used with their
# (i, j) labels, the posed outline, the clamp, the joint-setting marks) and
# the report gets a grid setup sheet. Edit the grid to match your plate.
# Every option left out keeps its default (`fixturegen init --template plain`
# lists them all, docs/config.md describes every key). Paths are relative to
# this file; lengths are millimetres.

# Drawings to solve: globs ("**" recurses), folders (every .dxf in them) or files.
inputs: ["*.dxf"]
# One folder for every output of the run.
output: out

# ---------------------------------------------------------------- import
layers: {links: "LINK*", hinges: "HINGE*", keepout: "KEEPOUT*"}
hinge_source: layer

# ---------------------------------------------------------------- search
solver:
  pin_diameter: 8.0      # the free-pin search uses the grid's pins too
  tolerances: false      # tolerances belong to drilled plates

# ---------------------------------------------------------------- the grid
fixture: grid            # grid (pins in grid holes) or plate (a drilled plate)
grid:
  pitch: 25.0            # distance between grid holes, mm
  hole_diameter: 8.0     # diameter of the grid holes, mm
  pin_diameter: null     # locating pin above the plate, mm (null: the hole diameter)
  max_joint_change_deg: 15.0   # largest change of a joint angle from the drawing
  size: null             # [holes in x, holes in y] of your plate (null: large enough)
  clamp_envelope: [40.0, 20.0] # sliding clamp body [length, width], mm, behind its pad
  clamp_designation: "sliding grid clamp, body 40 x 20 mm"
  alternatives: 4        # designs reported besides the best one

# ---------------------------------------------------------------- outputs
report:
  formats: [json, dxf, pdf, grid, preview]
  summary_pdf: true

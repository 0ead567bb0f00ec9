# A plate run: the fixture plate, clamp preload under a real load, the 1:1 template, the parts list.
# fixturegen production run. Run it with:   fixturegen run production.yaml
#
# For parts that go to the tool room: the default search, then the plate a
# shop drills (one reamed hole per dowel pin, one clamp that pushes the part
# against them, the clamp's preload under the load below), its drawing with a
# hole table and dimensions from the datum, a 1:1 template on A4 and the bill
# of materials (docs/plate.md). Edit the load, the plate material and the
# part designations to match the job. Every option left out keeps its default
# (`fixturegen init --template plain` lists them all, docs/config.md describes
# every key). Paths are relative to this file; lengths are millimetres.

# Drawings to solve: globs ("**" recurses), folders (every .dxf in them) or files.
inputs: ["*.dxf"]
# One folder for every output of the run.
output: out

# ---------------------------------------------------------------- import
layers: {links: "LINK*", hinges: "HINGE*", keepout: "KEEPOUT*"}
hinge_source: layer

# ---------------------------------------------------------------- search
solver:
  pin_diameter: 6.0      # the dowel pins' diameter, mm
  pin_clearance: 0.5     # gap a pin keeps from every link it does not touch, beyond part.profile_tolerance, mm
  min_pin_gap: 4.0       # room between two pins for drilling and reaming, mm
  tolerances: true       # certified locator tolerances (the hole tolerances come from them)
  # the load the fixture must hold while the part is worked on: force [fx, fy]
  # (N) at the reference point, moment (N·mm) about it, one moment per hinge
  load: {force: [0.0, -20.0], moment: 0.0, hinge_moments: []}

# ---------------------------------------------------------------- fixture plate
plate:
  clamp: auto            # auto (a catalogue clamp fits, smallest preload), none, or L1, L2, ...
  clamp_catalog: null    # clamp catalogue YAML (null: the built-in one, docs/plate.md)
  clamp_envelope: null   # largest clamp body [length, width], mm (null: any catalogue size)
  clamp_thread: null     # only clamps with this mounting thread, e.g. M6 (null: any)
  clamp_designation: null  # the clamp in the bill of materials (null: the catalogue's)
  disturbance: 20.0      # force the part must resist while it is worked on, N
  safety: 2.0            # factor on the clamp force
  seating_force: 10.0    # least clamp set force, N
  min_web: 2.0           # least plate material between two holes, mm
  margin: 20.0           # plate material round the part, pins and clamp, mm
  rotation: auto         # the rotation that gives the smallest plate
  thickness: 15.0        # plate thickness, mm
  material: "S355J2 steel plate, ground both faces"  # bill of materials
  mounting: corners      # four counterbored corner holes for ISO 4762 screws, or none
  mounting_thread: M8    # screws of the corner holes
  fit: H7                # ISO fit of the pin holes
  fit_play: 0.01         # pin displacement in its hole besides position error, mm
  min_tolerance: 0.01    # warn when a hole position zone radius is below this, mm
  pin: null              # null: ISO 8734 - d x L - A - St, L from the plate and the part
  pin_engagement: null   # depth of the pin in the plate, mm (null: plate thickness, <= 2.5 d)
  drawing_number: null   # title block (null: FG-<part name>)
  revision: A
  drawn_by: null         # title block (null: blank)
  date: null             # title block (null: today, UTC)
part:
  thickness: 3.0         # part thickness, mm (dowel pin length)

# ---------------------------------------------------------------- outputs
report:
  formats: [json, dxf, pdf, plate, template, holes, preview]
  summary_pdf: true

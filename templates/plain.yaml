# A plain production run: every option, with its default and what it does.
# fixturegen production run. Run it with:   fixturegen run production.yaml
#
# Every option is listed with its default; delete what you do not change.
# Paths are relative to this file. Lengths are millimetres. docs/config.md
# describes every key; docs/production-runs.md the run itself.

# Drawings to solve: globs ("**" recurses), folders (every .dxf in them) or files.
inputs: ["*.dxf"]
# One folder for every output: PART.result.json, PART.fixture.dxf,
# PART.report.pdf, PART.plate.dxf, PART.template.pdf, PART.holes.csv and
# PART.preview.svg per part, and summary.json, .csv, .pdf and .html.
output: out
# Output name per part. Fields: {stem} (pliers), {name} (pliers.dxf),
# {parent} (the drawing's folder); use "{parent}_{stem}" when two folders
# hold drawings of the same name.
naming: "{stem}"

# ---------------------------------------------------------------- import
# Layer name patterns (fnmatch, case-insensitive).
layers:
  links: "LINK*"        # closed outlines: one link per outermost loop
  hinges: "HINGE*"      # POINT, CIRCLE centre or INSERT point: one hinge each
  keepout: "KEEPOUT*"   # closed outlines no locator may touch
  include_hidden: false # also read frozen and switched-off layers
# Where hinges come from: layer (marks on the hinge layers) or holes
# (coincident round pin holes of two links; no hinge layer needed).
hinge_source: layer
# Drawing units: null honours $INSUNITS (none: millimetres, with a warning);
# or one of mm, cm, m, inch, in, ft, um, mil, uin, dm, km, nm, yd, mi,
# us_ft, us_in, us_yd, us_mi to override it.
units: null
# Largest gap closed when chaining open LINE/ARC/polyline pieces, mm;
# null: 1e-4 of the drawing's extent, at least 0.01 mm (closed gaps are warned of).
join_tol: null
# one: the drawing is one part; each: every group of hinge-joined links is a
# part of its own (a sheet of parts), written as {stem}-1, {stem}-2, ...
parts: one
# On a sheet: auto leaves out a sheet border (a rectangle round nearly every
# outline, holding parts or one part in a drawing frame, itself not cut);
# none: every outline may be a part; outer: the rectangle round every other
# outline is a border whatever it holds; a layer pattern ("BORDER*"): every
# outline on those layers is border or title block.
borders: auto
# On a sheet, outlines of less material area than this are specks, mm2.
min_part_area: 1.0
# On a sheet, rows of small outlines of one height (vector text, logos) are not parts.
text_rule: true
# hinge_source holes: largest distance between two pin-hole centres, mm.
hole_tol: 0.05
# Curve flattening error, relative to the part's size.
flatten_rel: 1.0e-05
# Name of the link to make link 1 (a chain end); null: the documented default end.
base_link: null

# ---------------------------------------------------------------- search
solver:
  strategy: default      # default (restarts + refinement) or paper (Algorithm 1)
  seed: 0                # same seed, same result
  budget_s: null         # anytime search for this many seconds per part; null: fixed effort
  restarts: 32           # grasps that climb to the end (best one kept), >= 1
  starts: 256            # random starts, halved every 3 steps down to restarts, >= 1
  kicks: 32              # perturbed copies of the best grasps climbed again, per round, >= 0
  candidates: 2000       # target number of candidate contacts, >= 10
  spacing: null          # candidate spacing along the outline, mm; null: length / candidates
  corner_angle_deg: 20.0 # a tangent jump larger than this is a sharp corner, degrees
  corner_clearance: null # no contact this close to a sharp corner, mm; null: 0.5 % of part size
  use_holes: false       # allow contacts on holes other than hinge pin holes
  reference_point: null  # override of c, [x, y] mm; null: area-weighted centroid
  torque_scale: null     # override of rho, mm; null: farthest outline point from c
  max_iterations: 500    # cap on improvement steps per start, >= 1
  refine: true           # continuous refinement of each contact along its edge
  pin_diameter: 6.0      # locator pin diameter, mm
  pin_clearance: null    # gap a pin keeps from the links it does not touch beyond part.profile_tolerance, mm; null: the profile tolerance again
  check_pins: true       # drop contacts whose tangent pin would overlap the part
  allowed_links: null    # 1-based links locators may touch, e.g. [1, 2]; null: all
  reachable: null        # polygons a contact must lie in, e.g. [[[0, 0], [100, 0], [100, 50]]]
  keepouts: []           # extra keep-out polygons (same form) besides the drawing's
  min_pin_gap: 0.0       # minimum gap between two pins, mm
  tolerances: true       # compute locator tolerance intervals
  tolerance_alpha: 0.5   # intervals keep Q1 >= alpha * Q1_opt, in (0, 1)
  alternatives: 3        # ranked alternative designs besides the chosen one (each differs in >= 2 contacts)
  load: null             # external load for the load check; null: worst case only. E.g.
  #  load:
  #    force: [0.0, -10.0]    # N at the reference point
  #    moment: 0.0            # N·mm about the reference point
  #    hinge_moments: []      # N·mm, one per hinge

# ---------------------------------------------------------------- fixture plate
# The plate a shop drills: one locator becomes the clamp, the others dowel pins
# in reamed holes (docs/plate.md).
plate:
  clamp: auto            # auto (a catalogue clamp fits, smallest preload), none, or L1, L2, ...
  clamp_catalog: null    # clamp catalogue YAML (null: the built-in one, docs/plate.md)
  clamp_envelope: null   # largest clamp body [length, width], mm (null: any catalogue size)
  clamp_thread: null     # only clamps with this mounting thread, e.g. M6 (null: any)
  clamp_designation: null  # the clamp in the bill of materials (null: the catalogue's)
  disturbance: 20.0      # force the part must resist while it is worked on, N
  safety: 2.0            # factor on the clamp force
  seating_force: 10.0    # least clamp set force, N
  min_web: 2.0           # least plate material between two holes, and a pin hole and the clamp's holes, mm
  margin: 20.0           # plate material round the part, pins and clamp, mm
  rotation: 0            # 0 (plate axes = drawing axes) or auto (the smallest plate)
  thickness: 15.0        # plate thickness, mm
  material: "S355J2 steel plate, ground both faces"  # bill of materials
  mounting: corners      # four counterbored corner holes for ISO 4762 screws, or none
  mounting_thread: M8    # screws of the corner holes
  fit: H7                # ISO fit of the pin holes
  fit_play: 0.01         # pin displacement in its hole besides position error, mm
  min_tolerance: 0.01    # warn when a hole position zone radius is below this, mm
  position_zone_required: 0.05  # ISO 1101 position zone (diameter, mm) the shop holds on a pin hole; 0: none (the fit's play still counts)
  pad_room: 1.0          # least gap between the clamp's pad and any pin, mm
  tradeoff_zones: [0.0, 0.02, 0.05, 0.1, 0.2]  # zone diameters (mm) of the Q1 price table
  pin: null              # null: ISO 8734 - d x L - A - St, L from the plate and the part
  pin_engagement: null   # depth of the pin in the plate, mm (null: plate thickness, <= 2.5 d)
  drawing_number: null   # title block (null: FG-<part name>)
  revision: A
  drawn_by: null         # title block (null: blank)
  date: null             # title block (null: today, UTC)
part:
  thickness: 3.0         # part thickness, mm (dowel pin length)
  profile_tolerance: 0.1 # how far the real outline may lie from the drawn one, mm (laser or waterjet cut)

# ---------------------------------------------------------------- modular grid
# fixture: grid designs pins in the holes of a modular grid plate instead, the
# joints opened or closed within a limit, and writes PART.grid.dxf (docs/grid.md).
fixture: plate           # plate (a drilled plate) or grid (pins on a modular grid)
grid:
  pitch: 25.0            # distance between grid holes, mm
  hole_diameter: 8.0     # diameter of the grid holes, mm
  pin_diameter: null     # locating pin diameter above the plate, mm (null: the hole diameter)
  max_joint_change_deg: 15.0   # largest change of a joint angle from the drawing, degrees
  size: null             # [holes in x, holes in y] of the grid plate (null: large enough)
  clamp_envelope: [40.0, 20.0] # sliding clamp body [length, width], mm, behind its pad
  clamp_designation: "sliding grid clamp, body 40 x 20 mm"  # clamp in the setup sheet
  alternatives: 4        # designs reported besides the best one

# ---------------------------------------------------------------- outputs
report:
  formats: [json, dxf, pdf, plate, template, holes, preview]  # reporters per part (entry points fixturegen.reporters)
  summary_pdf: true           # write summary.pdf
  summary_html: true          # write summary.html (the run as a page, with previews)
  thumbnails: true            # a drawing of each solved part in summary.pdf

# ---------------------------------------------------------------- execution
executor:
  kind: process     # serial (this process), process (worker processes), dask (a cluster)
  workers: null     # worker processes; null: CPU cores (dask: LocalCluster workers)
  address: null     # dask scheduler, e.g. tcp://10.0.0.5:8786; null: a LocalCluster here
  memory_mb: null   # memory limit per worker, MB; null: physical memory / workers
# Seconds one part may take before it is stopped and recorded as failed;
# null or .inf: no limit.
timeout: 300.0
# Skip parts whose drawing (SHA-256) and settings match their existing result.json.
resume: false
# Exit 1 when any part has a warning or a plate that cannot be built (--strict).
strict: false

# Per-input settings, merged onto the ones above in order; `match` is a glob on
# the input's path relative to this file, or on its file name. Any import key
# (layers, hinge_source, units, join_tol, parts, hole_tol, flatten_rel, base_link),
# any solver key and any plate key may be given.
overrides: []
#  - match: "caliper_holes.dxf"
#    hinge_source: holes
#  - match: "big/*.dxf"
#    solver: {candidates: 4000, restarts: 16}

# A fast first look: a coarse search, no refinement, no tolerance intervals (~10x faster per part).
# fixturegen production run. Run it with:   fixturegen run production.yaml
#
# For screening many drawings quickly: fewer candidate contacts, starts,
# climbers and kicks, no continuous refinement and no locator tolerance
# intervals (about 0.05 s of search per part instead of 0.5-1 s). Q1 comes out lower
# than with the default search and the locators carry no tolerance_mm; run the
# plain template's settings on the parts you build. Every option left out keeps
# its default (`fixturegen init --template plain` lists them all, docs/config.md
# describes every key). Paths are relative to this file; lengths are millimetres.

# Drawings to solve: globs ("**" recurses), folders (every .dxf in them) or files.
inputs: ["*.dxf"]
# One folder for every output of the run.
output: out

# ---------------------------------------------------------------- import
layers: {links: "LINK*", hinges: "HINGE*", keepout: "KEEPOUT*"}
# layer (hinge marks on the hinge layers) or holes (coincident round pin holes).
hinge_source: layer

# ---------------------------------------------------------------- search
solver:
  candidates: 600   # target number of candidate contacts (default 2000)
  starts: 2         # random starts (default 256)
  restarts: 2       # grasps that climb to the end (default 32)
  kicks: 4          # perturbed copies of the best grasps climbed again (default 32)
  refine: false     # no continuous refinement of the contacts (default true)
  tolerances: false # no locator tolerance intervals (default true)

# ---------------------------------------------------------------- outputs
report:
  formats: [json, dxf, pdf, preview]
  summary_pdf: true

# Per-input settings, e.g. a drawing drawn with pin holes and no hinge layer:
overrides: []
#  - match: "caliper_holes.dxf"
#    hinge_source: holes

# A sheet of parts: every closed outline on any layer, pin holes as hinges, one fixture per part.
# fixturegen production run. Run it with:   fixturegen run production.yaml
#
# For drawings as they come from laser sheets and parts lists: several parts
# in one drawing, no LINK or HINGE layers, dimensions, hatches and centre
# lines beside the outlines. Every closed outline on any layer is a link,
# coincident round pin holes of two links are their hinge, and each group of
# hinge-joined links is a part of its own: sheet.dxf gives sheet-1, sheet-2,
# ... numbered in reading order (top row first, left to right), one summary
# row each. What was ignored, and why, is in `fixturegen check --each -v`
# (docs/preparing-drawings.md). Every option left out keeps its default
# (`fixturegen init --template plain` lists them all, docs/config.md describes
# every key). Paths are relative to this file; lengths are millimetres.

# Drawings to solve: globs ("**" recurses), folders (every .dxf in them) or files.
inputs: ["*.dxf"]
# One folder for every output of the run.
output: out

# ---------------------------------------------------------------- import
# every layer holds outlines; dimensions, text, hatches, points and dashed
# (centre, hidden) lines are never outlines
layers: {links: "*", hinges: "HINGE*", keepout: "KEEPOUT*"}
# hinges from coincident round pin holes of two links
hinge_source: holes
# each group of hinge-joined links is its own part (one: the whole drawing is one part)
parts: each
# largest gap closed between outline pieces, mm; null: 1e-4 of the drawing's
# extent, at least 0.01 mm (each gap closed is a warning)
join_tol: null

# ---------------------------------------------------------------- outputs
report:
  formats: [json, dxf, pdf, plate, template, holes, preview]
  summary_pdf: true

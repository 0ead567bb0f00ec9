# Every sample drawing, solved with the default settings:
#     fixturegen run samples/production.yaml
# Paths are relative to this file; outputs go to samples/out/.
inputs: ["*.dxf"]
output: out
layers: {links: "LINK*", hinges: "HINGE*", keepout: "KEEPOUT*"}
hinge_source: layer
overrides:
  # Drawn without a hinge layer: the hinges are the coincident round pin holes.
  - match: "caliper_holes.dxf"
    hinge_source: holes

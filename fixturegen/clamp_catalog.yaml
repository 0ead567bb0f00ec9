# The built-in clamp catalogue of fixturegen (docs/plate.md, "Clamps from a catalogue").
#
# Generic kinds with the dimensions common to the published ranges of the usual
# makers (side-thrust pins, spring plungers in a block, push-type toggle clamps,
# screw clamps with a swivel thrust pad); order the real part by these figures.
# Every length is mm, every force N. In a clamp's own frame "along" runs from the
# centre of its pressure pad outwards, away from the part, "across" to its left:
#   footprint        [length along, width across] of the body on the plate,
#                    from the pad centre outwards, centred on the push axis
#   mounting_holes   [along, across] of each tapped hole in the plate
#   mounting_thread  ISO metric thread of those holes (ISO 261)
#   base_thickness   what the screws clamp (flange or block), for their length
#   pad_diameter     the pressure pad (or thrust pin) that touches the part
#   stroke           travel of the pad
#   force            [min, max] force the clamp can be set to
format: fixturegen.clamps/1
clamps:
  - id: STP-6
    kind: side-thrust pin
    designation: "side-thrust pin, flanged, thrust pin 6 mm, flange 26 x 16 x 5 mm"
    footprint: [26, 16]
    mounting_holes: [[16, -5], [16, 5]]
    mounting_thread: M4
    base_thickness: 5
    pad_diameter: 6
    stroke: 1.5
    force: [5, 30]
  - id: SP-M10-B
    kind: spring plunger
    designation: "spring plunger M10, heavy spring, pin 6 mm, in a block 32 x 20 x 12 mm"
    footprint: [32, 20]
    mounting_holes: [[21, -6], [21, 6]]
    mounting_thread: M6
    base_thickness: 6
    pad_diameter: 6
    stroke: 3
    force: [15, 80]
  - id: SP-M16-B
    kind: spring plunger
    designation: "spring plunger M16, heavy spring, pin 10 mm, in a block 40 x 28 x 16 mm"
    footprint: [40, 28]
    mounting_holes: [[27, -9], [27, 9]]
    mounting_thread: M6
    base_thickness: 8
    pad_diameter: 10
    stroke: 4
    force: [40, 200]
  - id: SC-M10
    kind: screw clamp
    designation: "screw clamp block, thrust screw M10 with swivel pad 12 mm, block 36 x 32 x 25 mm"
    footprint: [36, 32]
    mounting_holes: [[24, -10], [24, 10]]
    mounting_thread: M6
    base_thickness: 10
    pad_diameter: 12
    stroke: 10
    force: [150, 3000]
  - id: TC-PUSH-S
    kind: push-type toggle clamp
    designation: "push-type toggle clamp, light, plunger 10 mm with pad 10 mm, base 75 x 26 mm"
    footprint: [75, 26]
    mounting_holes: [[46, -8], [46, 8], [66, -8], [66, 8]]
    mounting_thread: M5
    base_thickness: 3
    pad_diameter: 10
    stroke: 16
    force: [50, 900]
  - id: SC-M16
    kind: screw clamp
    designation: "screw clamp block, thrust screw M16 with swivel pad 20 mm, block 50 x 45 x 35 mm"
    footprint: [50, 45]
    mounting_holes: [[33, -15], [33, 15]]
    mounting_thread: M8
    base_thickness: 14
    pad_diameter: 20
    stroke: 15
    force: [400, 8000]
  - id: TC-PUSH-M
    kind: push-type toggle clamp
    designation: "push-type toggle clamp, medium, plunger 16 mm with pad 12 mm, base 110 x 36 mm"
    footprint: [110, 36]
    mounting_holes: [[68, -11], [68, 11], [96, -11], [96, 11]]
    mounting_thread: M6
    base_thickness: 4
    pad_diameter: 12
    stroke: 25
    force: [100, 2200]

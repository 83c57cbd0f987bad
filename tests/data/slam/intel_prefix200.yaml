image: intel_prefix200.pgm
mode: trinary
resolution: 0.05
origin: [-11.849999999999994, -23.849999999999994, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

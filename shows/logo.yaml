# An SVG logo (shows/logo.svg: a blue ring around a gold star) flown in both modes:
# first along its outlines, then filling its shapes. Colours come from the drawing.
show: logo
drones: 100
seed: 0
home:
  spacing: 3.0
limits:
  min_separation: 1.5
formations:
  - name: logo-outline
    at: 28.0
    hold: 3.0
    shape: {svg: logo.svg, mode: outline}   # drones spaced along every edge
    size: 32
    center: [0, 0, 24]
  - name: logo-fill
    at: 46.0
    hold: 3.0
    shape: {svg: logo.svg, mode: fill}      # drones on a lattice inside the shapes
    size: 32
    center: [0, 0, 24]
land: 90.0

show: bench-layers
drones: 1000
seed: 0
formations:
  - name: wall
    at: 55
    hold: 5
    shape: {grid: {width: 72, height: 72}, plane: xz}
    center: [0, 0, 50]
    transition: {style: staggered, order: height, spread: 8, profile: linear}
landing: {style: staggered, order: height, spread: 8, profile: linear}
land: 130

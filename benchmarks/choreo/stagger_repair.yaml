show: bench-stagger-repair
drones: 1000
seed: 0
formations:
  - {name: globe, at: 45, hold: 5, shape: {sphere: {radius: 23}}, center: [0, 0, 45]}
  - name: wall
    at: 85
    hold: 5
    shape: {grid: {width: 72, height: 72}, plane: xz}
    center: [0, 0, 50]
    transition: {style: staggered, order: distance, spread: 10}
land: 160

show: bench-park
drones: 1000
seed: 0
formations:
  - {name: few, at: 45, hold: 5, drones: 300, shape: {grid: {width: 40, height: 40}, plane: xz}, center: [0, 0, 40]}
  - {name: all, at: 95, hold: 5, shape: {sphere: {radius: 23}}, center: [0, 0, 45]}
land: 160

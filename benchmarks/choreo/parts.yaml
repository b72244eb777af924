show: bench-parts
drones: 1000
seed: 0
formations:
  - name: scene
    at: 60
    hold: 5
    parts:
      - {name: halo, shape: {circle: {radius: 60}, plane: xy}, drones: 160, center: [0, 0, 50]}
      - {name: globe, shape: {sphere: {radius: 15}}, drones: 400, center: [0, 0, 50]}
      - {name: base, shape: {grid: {width: 80, height: 20}, plane: xz}, drones: 240, center: [0, 0, 20]}
land: 130

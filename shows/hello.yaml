# A small show that compiles in seconds: 64 drones, a ring, a sphere and a grid.
show: hello
drones: 64
seed: 0
timestep: 0.05
home:
  spacing: 3.0
limits:
  min_separation: 1.5
  max_speed_xy: 8.0
  max_speed_up: 3.0
  max_speed_down: 2.0
  max_acceleration: 4.0
  max_altitude: 120.0
formations:
  - name: ring
    at: 20.0
    hold: 4.0
    shape: {circle: {radius: 20}, plane: xz}
    center: [0, 0, 30]
    color: "#ff2000"
  - name: globe
    at: 36.0
    hold: 4.0
    shape: {sphere: {radius: 12}}
    center: [0, 0, 35]
    color: "#20a0ff"
  - name: wall
    at: 50.0
    hold: 4.0
    shape: {grid: {width: 28, height: 28}, plane: xz}
    center: [0, 0, 30]
    color: "#ffd000"
land: 95.0

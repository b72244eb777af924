# hello at 1,000 drones (benchmarks/robustness.py): a sphere and a wall, sized for 1.5 m.
show: hello1000
drones: 1000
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
  - name: globe
    at: 40.0
    hold: 4.0
    shape: {sphere: {radius: 30}}
    center: [0, 0, 50]
    color: "#20a0ff"
  - name: wall
    at: 64.0
    hold: 4.0
    shape: {grid: {width: 90, height: 90}, plane: xz}
    center: [0, 0, 55]
    color: "#ffd000"
land: 130.0

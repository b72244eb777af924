# A short show at 1,000 drones for robustness campaigns (benchmarks/robustness.py):
# take-off, a sphere, a horizontal grid, landing in 60 s; sized for 1.5 m separation.
show: short1000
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
    at: 20.0
    hold: 4.0
    shape: {sphere: {radius: 18}}
    center: [0, 0, 24]
    color: "#20a0ff"
  - name: carpet
    at: 36.0
    hold: 4.0
    shape: {grid: {width: 66, height: 66}, plane: xy}
    center: [0, 0, 20]
    color: "#ffd000"
land: 60.0

# A story in four scenes for 300 drones, using every choreography key (README "Choreography"):
# part of the fleet with dark parked drones, a composite formation of two parts, staggered
# take-off in layers, staggered and eased transitions, two moving formations, and a landing
# in layers.
show: story
drones: 300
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
# Drones a formation leaves out hover dark on a wall behind it (north, out of the audience's view).
parking: {center: [0, 45, 40], plane: xz, spacing: 3.0}
formations:
  - name: dawn            # a ring above a bar: 154 of the 300 drones
    at: 50.0
    hold: 6.0
    parts:
      - {name: sun, shape: {circle: {radius: 24}, plane: xz}, drones: 64, center: [0, 0, 40], color: "#ffb000"}
      - {name: horizon, shape: {grid: {width: 60, height: 6}, plane: xz}, drones: 90, center: [0, 0, 8], color: "#ff4000"}
    transition: {style: staggered, order: height, spread: 6}   # take-off in layers, top first
  - name: globe           # every drone, spinning a third of a turn
    at: 86.0
    hold: 16.0
    shape: {sphere: {radius: 13}}
    center: [0, 0, 40]
    color: "#20a0ff"
    transition: {style: staggered, order: wave, spread: 5, profile: smooth-out}
    motion: {rotate: {axis: z, degrees: 120}}
  - name: tide            # 200 drones drifting east and growing
    at: 128.0
    hold: 10.0
    drones: 200
    shape: {grid: {width: 36, height: 24}, plane: xz}
    center: [-6, 0, 35]
    color: "#30ff90"
    transition: {style: staggered, order: axis, axis: [1, 0, 0], spread: {depart: 4, arrive: 4}, profile: linear}
    motion: {translate: {offset: [10, 0, 0]}, scale: 1.15}
land: 200.0
landing: {style: staggered, order: height, spread: 6, profile: linear}   # land in layers

# Record scale (issue 19): 20,000 drones for 10 minutes, every bundled asset in both modes
# (shows/logo.svg as fill and outline, shows/rocket.glb as surface and volume), text and
# primitives, from the home grid and back. Too heavy for the test suite: .ci/run compiles
# it in a step of its own (`showc compile shows/record.yaml` prints seconds per stage and
# the peak memory at the end). Sizes are the smallest the shape sampler's advice allows
# with some room (targets >= 2.2 m apart); shapes that would need more than the sky holds
# at 20,000 drones (an outline, the text, the rocket's surface) fly part of the fleet while
# the others wait dark on a low parking carpet. Transitions are timed by the descent limit
# (2 m/s), the slowest.
show: record
drones: 20000
seed: 0
home:
  spacing: 3.0
limits:
  min_separation: 1.5
  max_altitude: 300.0
parking: {center: [0, 0, 30], plane: xy, spacing: 2.8}   # left-out drones wait low, dark
formations:
  - name: disk
    at: 40.0
    hold: 5.0
    shape: {circle: {radius: 175}, mode: fill, plane: xy}
    center: [0, 0, 40]
    color: "#2080ff"
  - name: logo-fill
    at: 85.0
    hold: 5.0
    shape: {svg: logo.svg, mode: fill, plane: xy}
    size: 500
    center: [0, 0, 60]
  - name: logo-outline
    at: 125.0
    hold: 5.0
    drones: 1500
    shape: {svg: logo.svg, mode: outline, plane: xy}
    size: 500
    center: [0, 0, 80]
  - name: text
    at: 190.0
    hold: 5.0
    drones: 5000
    shape: {text: "SHOWC", mode: fill}
    size: 620
    center: [0, 0, 100]
    color: "#ffffff"
  - name: rocket-surface
    at: 280.0
    hold: 5.0
    drones: 5000
    shape: {mesh: rocket.glb, fill: surface}
    size: 210
    center: [0, 0, 150]
  - name: rocket-volume
    at: 365.0
    hold: 5.0
    shape: {mesh: rocket.glb, fill: volume}
    size: 180
    center: [0, 0, 130]
  - name: sphere
    at: 440.0
    hold: 5.0
    shape: {sphere: {radius: 100}}
    center: [0, 0, 130]
    color: "#ff2060"
land: 600.0

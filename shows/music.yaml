# Lights timed to music: 64 drones, a one-minute synthesised track at 120 bpm (music.ogg,
# made by the project), every light effect, times written in bars, beats and cues.
show: music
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
music: {file: music.ogg, offset: 0.0, bpm: 120, first_beat: 0.5}
cues:
  - {name: drop, time: {bar: 10}}
  - {name: bridge, time: {bar: 18}}
  - {name: finale, time: {bar: 26}}
formations:
  - name: ring
    at: drop                           # bar 10 = 18.5 s
    hold: {bars: 2}
    shape: {circle: {radius: 20}, plane: xz}
    center: [0, 0, 30]
    color: "#ff2000"
    lights:
      - gradient: {axis: x, stops: ["#ff2000", "#ffd000", "#ff2000"]}
      - pulse: {beats: 1, duty: 0.6, low: 0.25}
      - fade: {to: "#20a0ff", start: {bar: 11}, duration: {bars: 1}}
  - name: globe
    at: bridge                         # bar 18 = 34.5 s
    hold: {bars: 3}
    lights_in: keep
    transition_lights:                 # on the way from the ring
      - pulse: {beats: 2, duty: 0.5, low: 0.15}
    shape: {sphere: {radius: 12}}
    center: [0, 0, 35]
    lights:
      - solid: "#103070"
      - gradient: {radial: true, stops: ["#ffffff", "#20a0ff", "#102060"], speed: 0.5}
      - sparkle: {color: white, density: 0.15, rate: 8, seed: 7, end: {bar: 20}}
      - strobe: {beats: 1, duty: 0.25, start: {bar: 20}}
  - name: wall
    at: finale                         # bar 26 = 50.5 s
    hold: {bars: 2}
    lights_in: dim
    shape: {grid: {width: 28, height: 28}, plane: xz}
    center: [0, 0, 30]
    lights:
      - image: {file: music_sun.png}
      - twinkle: {color: white, density: 0.2, rate: 4, seed: 3}
      - fade: {to: black, start: {beat: 105}, duration: {beats: 2}}
land: "1:35"

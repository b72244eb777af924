// showc preview: play the show's soundtrack in step with the show clock.
//
// The show clock (the preview server's playback) is the master. This script polls
// /showc/clock, extrapolates the show time between polls, and keeps an <audio> element
// on it: parked on the show time while paused, seeked on a jump, and at the show's speed
// with a small playback-rate nudge while playing. window.showcAudio exposes the element
// and the clock estimate (the browser tests measure the drift with it).
(() => {
  "use strict";
  const CLOCK = "/showc/clock";
  const audio = new Audio();
  audio.id = "showc-audio";
  audio.preload = "auto";
  audio.preservesPitch = true;
  audio.src = "/showc/audio";

  let state = null; // the last clock reply
  // The server's monotonic clock (s) minus ours (performance.now() / 1000), from the
  // fastest of the recent polls: a reply delayed by a busy page does not move it.
  let offset = null;
  const samples = []; // [round trip ms, offset s]
  let lead = 0.05; // s a seek lands behind the clock while playing (learnt; seeks aim ahead)
  let seekedAt = null; // [show time, performance.now()] of the last seek while playing
  let blocked = false; // the browser refused to start the audio without a click
  let seeks = 0;

  const button = document.createElement("button");
  button.textContent = "\u{1F50A} Click to enable sound";
  button.style.cssText =
    "position:fixed;left:16px;bottom:16px;z-index:10000;padding:8px 12px;" +
    "border-radius:6px;border:0;background:#1971c2;color:#fff;font:14px sans-serif;" +
    "display:none;cursor:pointer";
  button.addEventListener("click", () => {
    blocked = false;
    button.style.display = "none";
    audio.play().catch(() => {});
  });

  function attach() {
    document.body.appendChild(audio);
    document.body.appendChild(button);
  }
  if (document.body) attach();
  else document.addEventListener("DOMContentLoaded", attach);

  // Show time (s) now: the last clock reply moved on by the time since, at its speed.
  function showNow() {
    if (state === null || offset === null) return null;
    let t = state.time;
    if (state.playing) t += (performance.now() / 1000 + offset - state.at) * state.speed;
    return Math.min(t, state.end);
  }

  async function poll() {
    const t0 = performance.now();
    try {
      const reply = await fetch(CLOCK, { cache: "no-store" });
      if (reply.ok) {
        const next = await reply.json();
        const t1 = performance.now();
        // The server read its clock somewhere in t0..t1: take the middle of the fastest.
        samples.push([t1 - t0, next.at - (t0 + t1) / 2000]);
        if (samples.length > 50) samples.shift();
        offset = samples.reduce((a, b) => (b[0] < a[0] ? b : a))[1];
        state = next;
        sync();
      }
    } catch (e) {
      // the preview stopped: try again later
    }
    setTimeout(poll, state ? state.pollMs : 250);
  }

  function seek(to, playing) {
    seeks += 1;
    audio.currentTime = Math.max(0, to + (playing ? lead * state.speed : 0));
    seekedAt = playing ? performance.now() : null;
  }

  // How far behind a seek while playing lands: learnt from the drift after it (aimed
  // ahead by `lead` next time), half a second on or at the next seek, whichever first.
  function learn(drift) {
    lead = Math.max(0, Math.min(0.5, lead - drift / state.speed));
    seekedAt = null;
  }

  function sync() {
    const t = showNow();
    if (t === null) return;
    audio.muted = state.muted;
    audio.volume = state.volume;
    const target = t + state.offset; // track time, s
    const length = Number.isFinite(audio.duration) ? audio.duration : Infinity;
    const inTrack = target >= 0 && target < length;
    if (state.playing && inTrack && !blocked) {
      const drift = audio.currentTime - target;
      if (audio.paused) {
        seek(target, true);
        audio.playbackRate = state.speed;
        audio.play().catch(() => {
          blocked = true;
          button.style.display = "block";
        });
      } else if (Math.abs(drift) > state.hardSeek) {
        const since = seekedAt === null ? Infinity : performance.now() - seekedAt;
        if (!audio.seeking && since > 400) {
          if (since < 2000) learn(drift);
          seek(target, true);
        }
        audio.playbackRate = state.speed;
      } else {
        if (!audio.seeking && seekedAt !== null && performance.now() - seekedAt > 500) {
          learn(drift);
        }
        // Pull the drift to zero in about a third of a second, at most `nudge` of the speed.
        const k = Math.max(-state.nudge, Math.min(state.nudge, 3 * drift));
        const rate = Math.abs(drift) < 0.002 ? state.speed : state.speed * (1 - k);
        if (Math.abs(audio.playbackRate - rate) > 1e-4) audio.playbackRate = rate;
      }
    } else {
      if (!audio.paused) audio.pause();
      const park = Math.max(0, Math.min(target, Number.isFinite(length) ? length : target));
      if (Math.abs(audio.currentTime - park) > 0.001 && !audio.seeking) seek(park, false);
    }
  }

  setInterval(sync, 20);
  poll();

  window.showcAudio = {
    audio,
    showNow,
    trackNow: () => {
      const t = showNow();
      return t === null ? null : t + state.offset;
    },
    state: () => state,
    blocked: () => blocked,
    seeks: () => seeks,
    offset: () => offset,
    lead: () => lead,
  };
})();

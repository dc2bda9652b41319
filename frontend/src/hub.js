/**
 * The one state hub (after three.js editor's Editor.js and its signals): panels never
 * reach into each other; they read `hub.state`, change it through `hub.set`, and listen
 * to named signals. A signal is dispatched with one argument, the new value.
 */

export class Signal {
  constructor(name) {
    this.name = name;
    this.listeners = new Set();
  }

  add(fn) {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }

  dispatch(value) {
    for (const fn of [...this.listeners]) fn(value);
  }
}

/** The signals; each names the state key it announces (same name). */
export const SIGNAL_NAMES = [
  "capture", // the capture record {id, title, fps, n_frames, skeleton, ...}
  "motion", // {nFrames, nPoints, fps, positions: Float32Array}
  "runs", // the capture's runs, newest first
  "run", // the run shown in the lanes and plots (a RunDetail)
  "curves", // curves of the shown run {PART: {curves_fps, curves}} or null
  "frame", // the shared time cursor, a frame index at the capture's rate
  "playing", // true while playing
  "speed", // playback rate, 0.25 .. 2
  "selection", // {start, end} frames (end exclusive) or null: the loop selection
  "loop", // true: loop the selection (or the whole take)
  "view", // [t0, t1] seconds: the time range lanes and plots show
  "edit", // null, or {boundaries: {PART: [frames]}, selected: {part, frame} | null}
  "score", // the score of the shown run against a manual run, or null
  "compare", // {a, b, diff} or null
  "error", // a message for the page
  "markers", // the raw marker cloud of a C3D capture {nFrames, nMarkers, labels, positions}
  "markerMap", // the marker assignment being edited {role: [labels]}
  "markerRole", // the role a click in the marker cloud assigns to
  "notation", // the notation (舞踊譜) record being edited
  "lanes", // the notation editor's {items, selected}
  "palette", // the symbols the editor may place
];

export function createHub() {
  const signals = {};
  const state = {};
  for (const name of SIGNAL_NAMES) {
    signals[name] = new Signal(name);
    state[name] = null;
  }
  state.frame = 0;
  state.playing = false;
  state.speed = 1;
  state.loop = false;
  return {
    signals,
    state,
    /** Set a state key and dispatch its signal (unless the value is the same object). */
    set(name, value) {
      if (!(name in signals)) throw new Error(`hub: no signal named ${name}`);
      if (state[name] === value) return;
      state[name] = value;
      signals[name].dispatch(value);
    },
    on(name, fn) {
      if (!(name in signals)) throw new Error(`hub: no signal named ${name}`);
      return signals[name].add(fn);
    },
  };
}

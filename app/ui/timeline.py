"""The replay clock of the 3D arm and its controls (the main panel's "Motion" folder).

A Replay thread plays the last simulation on an ArmScene (and the reference pose q*(t) on its
ghost) at REPLAY_FPS poses a second, through a Clock: run time = position + speed · (wall time
since the anchor), clamped to the run's duration T. A new simulation plays as before the
timeline existed: rest at the start, play, rest at the end, and again, for as long as the page
is open and the student works in it: after IDLE_S without a move of theirs (a slider, a control)
it pauses at the end pose — a looping replay costs the server about 4 % of a core a student,
mostly this thread's own posing and cursor work (bench/replay.py), an idle tab nothing. The student can pause, play from where the arm
is (from the start once it is at the end; it loops on from there), choose the speed (×0.1 … ×1)
and scrub the time slider, which pauses the replay and poses the arm (and ghost) at that time.

The time the arm shows goes to `on_time(t, send)` (the session forwards it to the plots' time
cursors). A plotly figure travels whole, so the cursor is throttled: at most once per
CURSOR_PERIOD_S while playing, at most once per SCRUB_PERIOD_S while a slider is dragged (the
last position always sent), at once on a jump, a pause or the end of a run.
"""
from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from typing import Callable, ContextManager

import numpy as np

from app.ui import scene
from app.ui.scene import ArmScene

log = logging.getLogger("armlab.ui")

REPLAY_FPS = 40.0          # pose updates per second during a replay (≥ 30 asked)
HOLD_START_S = 0.6         # the arm rests at the start pose before each automatic replay …
HOLD_END_S = 1.2           # … and at the end pose after it
LABEL_EVERY = 4            # the clock label and the time slider change at REPLAY_FPS / 4
IDLE_S = 300.0             # the replay loops until the student has not moved anything for this long
FIRST_FRAME_DELAY_S = 0.05 # the first pose of a replay waits this long (> viser's 1/60 s batch)
# A cursor re-send is the whole figure. Measured (the lessons' time plots, after their first
# run): 7–55 kB of JSON, 0.1–0.4 ms median to encode and queue on the server; ~25 ms (max ~35)
# of Plotly.react for the step response in SwiftShader Chromium (tests/e2e/test_timeline_e2e.py
# prints it). ~3 a second per time plot keeps the page's main thread mostly free while playing.
CURSOR_PERIOD_S = 0.3      # while playing: ≤ 3.3 cursor updates a second per time plot
SCRUB_PERIOD_S = 0.1       # while the time slider is dragged: ≤ 10 a second, the last one sent
# viser's page applies the GUI updates of a message batch after the batch's removals: an update
# that reaches the page with its element's removal is an error there. Before a lesson's elements
# go, the session waits until the replay's last GUI update, and the views' last redraw, are this old.
SETTLE_S = 0.25
SPEEDS = {"×0.1": 0.1, "×0.25": 0.25, "×0.5": 0.5, "×1": 1.0}
MAGNIFY_LABEL = "Magnify"
MAGNIFY = {"auto": None, "×1 (true)": 1, "×5": 5, "×10": 10, "×20": 20, "×50": 50, "×100": 100}   # None: app.ui.views.core.magnification
TIME_LABEL = "Time [s]"
TIME_STEP_S = 0.01
PLAY_LABEL, PAUSE_LABEL = "Play", "Pause"          # with viser's icons (⏸ has no glyph in the page's font)
PLAY_ICON, PAUSE_ICON = "player-play", "player-pause"


@dataclass
class Clock:
    """Run time against wall time: at(wall) = position + speed · (wall − anchor) while playing,
    clamped to [0, duration]; `position` while paused. Every change re-anchors, so the run time
    is continuous across speed changes."""

    duration: float = 0.0
    speed: float = 1.0
    position: float = 0.0
    anchor: float = 0.0
    playing: bool = False

    def _clamp(self, x: float) -> float:
        return min(max(float(x), 0.0), self.duration)

    def at(self, wall: float) -> float:
        if not self.playing:
            return self.position
        return self._clamp(self.position + self.speed * (wall - self.anchor))

    def start(self, wall: float, position: float | None = None) -> None:
        self.position = self.at(wall) if position is None else self._clamp(position)
        self.anchor, self.playing = wall, True

    def pause(self, wall: float) -> None:
        self.position, self.anchor, self.playing = self.at(wall), wall, False

    def seek(self, position: float, wall: float) -> None:
        self.position, self.anchor = self._clamp(position), wall

    def set_speed(self, speed: float, wall: float) -> None:
        if not speed > 0:
            raise ValueError(f"speed must be > 0, got {speed!r}")
        self.position, self.anchor, self.speed = self.at(wall), wall, float(speed)

    def at_end(self, wall: float) -> bool:
        return self.at(wall) >= self.duration

    def wall_to_end(self, wall: float) -> float:
        """Wall seconds until the end of the run at the current speed (0 if paused or there)."""
        return (self.duration - self.at(wall)) / self.speed if self.playing else 0.0


class Throttle:
    """Passes the newest value to send(value) at most once per `gap` seconds (gap chosen per
    offer; 0 = at once). A value held back is sent by due() once its time comes, so the last
    value is never lost. A value equal to the last one sent is not sent again."""

    def __init__(self, send: Callable[[float], None], now: Callable[[], float] = time.monotonic):
        self._send, self._now = send, now
        self.last: float | None = None        # the value last sent
        self._at = -float("inf")             # when
        self._pending: tuple[float, float] | None = None   # (value, when it may go)
        self.sends = 0

    def offer(self, value: float, gap: float = 0.0) -> bool:
        now = self._now()
        if value == self.last:
            self._pending = None
            return False
        if now - self._at >= gap:
            self._pending = None
            self._go(value, now)
            return True
        self._pending = (value, self._at + gap)
        return False

    def due(self) -> float | None:
        """Send the held-back value if its time has come; seconds until it may go, else None."""
        if self._pending is None:
            return None
        value, when = self._pending
        now = self._now()
        if now >= when:
            self._pending = None
            if value != self.last:
                self._go(value, now)
            return None
        return when - now

    def forget(self, value: float | None) -> None:
        """`value` is now shown by other means (e.g. drawn with a new figure)."""
        self.last, self._pending = value, None

    def _go(self, value: float, now: float) -> None:
        self.last, self._at = value, now
        self.sends += 1
        self._send(value)


class Controls:
    """The "Motion" folder: play/pause, speed, time slider. Bound to a Replay by Replay itself;
    values the server sets (the slider following the replay) do not count as the student's."""

    def __init__(self, gui, duration: float = 1.0):
        self.folder = gui.add_folder("Motion")
        with self.folder:
            self.button = gui.add_button(PAUSE_LABEL, icon=PAUSE_ICON, hint="Play / pause the replay of the motion")
            self.speed = gui.add_dropdown("Speed", options=tuple(SPEEDS), initial_value="×1")
            self.magnify = gui.add_dropdown(MAGNIFY_LABEL, options=tuple(MAGNIFY), initial_value="auto",
                                            hint="Show the joints' motion from the start pose multiplied "
                                                 "(auto: a motion of a few degrees is shown larger, "
                                                 "and the label over the arm says by how much)")
            self.slider = gui.add_slider(TIME_LABEL, min=0.0, max=_step_up(duration), step=TIME_STEP_S,
                                         initial_value=0.0, hint="Scrub the motion (pauses the replay)")
        self._playing = True

    def bind(self, replay: "Replay") -> None:
        self._replay = replay
        self.button.on_click(self.guarded(replay.toggle))
        self.speed.on_update(self.guarded(lambda: replay.set_speed(SPEEDS.get(self.speed.value, 1.0))))
        self.slider.on_update(self.guarded(lambda: replay.scrub(float(self.slider.value))))

    def guarded(self, fn: Callable[[], None]) -> Callable:
        """A control's callback: the student's moves only (the loop goes on IDLE_S from each),
        and an error is logged, never raised into the page."""
        def cb(event) -> None:
            if getattr(event, "client", None) is None:     # the server set it: not a student
                return
            try:
                self._replay.active()
                fn()
            except Exception:  # a control must never take the page down
                log.exception("timeline control")
        return cb

    @property
    def magnification(self) -> int | None:
        return MAGNIFY.get(self.magnify.value)

    def set_playing(self, playing: bool) -> bool:
        if playing == self._playing:
            return False
        self._playing = playing
        self.button.label = PAUSE_LABEL if playing else PLAY_LABEL
        self.button.icon = PAUSE_ICON if playing else PLAY_ICON
        return True

    def set_duration(self, duration: float) -> None:
        top = _step_up(duration)
        if self.slider.max != top:
            if self.slider.value > top:
                self.slider.value = 0.0
            self.slider.max = top

    def time_change(self, t: float) -> tuple[object, str, float] | None:
        """The time slider's change to show run time t (None: it shows it already)."""
        v = round(round(t / TIME_STEP_S) * TIME_STEP_S, 6)
        return None if self.slider.value == v else (self.slider, "value", v)

    def remove(self) -> None:
        self.folder.remove()


def _step_up(duration: float) -> float:
    """The slider's end: the duration rounded up to the slider's step."""
    return max(TIME_STEP_S, round(np.ceil(round(duration / TIME_STEP_S, 6)) * TIME_STEP_S, 6))


@dataclass
class Track:
    t: np.ndarray
    Q: np.ndarray
    Q_ref: np.ndarray | None
    label: Callable[[int], str] | None
    extra: Callable[[int], list] | None = None   # row → more changes for the same frame (ellipsoid, banner)


class Replay:
    """Plays the last simulation's q(t) on an ArmScene (and q*(t) on its ghost) through a Clock.
    play() replaces the motion at once (the newest simulation wins); rewind() parks it at t = 0
    before a new run's figures are drawn; scrub/pause/resume/toggle/set_speed come from the
    controls; stop() ends the thread. Every command only changes the state under the lock and
    wakes the thread, which does the sending: a drag's values coalesce."""

    def __init__(self, arm: ArmScene, atomic: Callable[[], ContextManager], ghost: ArmScene | None = None,
                 controls: Controls | None = None, on_time: Callable[[float, bool], None] | None = None,
                 name: str = "armlab-replay", now: Callable[[], float] = time.monotonic,
                 start_thread: bool = True):
        self.arm, self.ghost, self.controls = arm, ghost, controls
        self._atomic = atomic
        self._on_time = on_time
        self._now = now
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._track: Track | None = None
        self.clock = Clock()
        self.mode = "idle"              # "auto" (looping), "idle" (paused)
        self._phase, self._deadline = "", 0.0
        self._idle_at = 0.0             # the loop pauses at the first end of a run after this (now())
        self._next_frame, self._n = 0.0, 0
        self._redraw = False            # idle: show the clock's position once (scrub, pause)
        self._scrubbed = False
        self._stopped = False
        self.frames = 0                 # pose updates sent (for tests and the benchmark)
        self.shown: tuple[float, int] | None = None   # (run time, row) last shown
        self.gui_sent_at = -float("inf")   # when this replay last updated a GUI element (now())
        self.cursor = Throttle(self._send_time, now)
        if controls is not None:
            controls.bind(self)
        self.thread = threading.Thread(target=self._run, name=name, daemon=True)
        if start_thread:
            self.thread.start()

    # --- commands (any thread) -------------------------------------------------------------------
    def play(self, t: np.ndarray, Q: np.ndarray, label: Callable[[int], str] | None = None,
             Q_ref: np.ndarray | None = None, extra: Callable[[int], list] | None = None) -> None:
        """extra(i): the changes of other scene or GUI elements that go with row i's pose (sent in
        the same atomic frame; called on the replay's thread only)."""
        if len(t) == 0:
            return
        with self._lock:
            self._track = Track(np.asarray(t), np.asarray(Q), None if Q_ref is None else np.asarray(Q_ref), label,
                                extra)
            self.clock.duration = float(self._track.t[-1])
            self.clock.pause(self._now())
            self.clock.seek(0.0, self._now())
            self.mode, self._phase = "auto", "delay"
            self._deadline = self._now() + FIRST_FRAME_DELAY_S
            self._idle_at = self._now() + IDLE_S
            self._set_playing(True)
            if self.controls is not None:
                self.controls.set_duration(self.clock.duration)
            self._wake.set()

    def retrack(self, Q: np.ndarray, Q_ref: np.ndarray | None, label: Callable[[int], str] | None,
                extra: Callable[[int], list] | None = None) -> None:
        """The same run shown otherwise (e.g. magnified): new poses, the clock and mode kept."""
        with self._lock:
            if self._track is None:
                return
            self._track = Track(self._track.t, np.asarray(Q), None if Q_ref is None else np.asarray(Q_ref), label,
                                extra)
            if self.mode == "idle":
                self._redraw, self._scrubbed = True, False
            self._wake.set()

    def rewind(self) -> None:
        """A new run is about to be drawn: stop at t = 0 (nothing sent) and tell on_time that
        the figures drawn next carry the cursor at 0."""
        with self._lock:
            self.mode = "idle"
            self._redraw = False
            self.clock.pause(self._now())
            self.clock.seek(0.0, self._now())
            self.cursor.forget(0.0)
            if self._on_time is not None:
                self._on_time(0.0, False)
            self._wake.set()

    def scrub(self, position: float) -> None:
        """The time slider moved: pause there and show that time."""
        with self._lock:
            if self._track is None:
                return
            self.clock.pause(self._now())
            self.clock.seek(position, self._now())
            self.mode, self._redraw, self._scrubbed = "idle", True, True
            self._set_playing(False)
            self._wake.set()

    def pause(self) -> None:
        with self._lock:
            if self.mode == "idle":
                return
            self.clock.pause(self._now())
            self.mode, self._redraw, self._scrubbed = "idle", True, False
            self._set_playing(False)
            self._wake.set()

    def resume(self) -> None:
        """Play from where the arm is (from the start when it is at the end), and loop on."""
        with self._lock:
            if self._track is None:
                return
            now = self._now()
            start = 0.0 if self.clock.at_end(now) else self.clock.at(now)
            self.clock.start(now, start)
            self.mode, self._phase, self._redraw = "auto", "run", False
            self._next_frame, self._n = now, 0
            self._idle_at = now + IDLE_S
            self._set_playing(True)
            self._wake.set()

    def active(self) -> None:
        """The student moved something: the loop goes on for IDLE_S from now."""
        with self._lock:
            self._idle_at = self._now() + IDLE_S

    def toggle(self) -> None:
        with self._lock:
            (self.pause if self.mode != "idle" else self.resume)()

    def set_speed(self, speed: float) -> None:
        with self._lock:
            self.clock.set_speed(speed, self._now())
            self._wake.set()

    def stop(self, timeout: float = 2.0) -> None:
        with self._lock:
            self._stopped = True
            self._wake.set()
        if self.thread.is_alive() and threading.current_thread() is not self.thread:
            self.thread.join(timeout)

    @property
    def playing(self) -> bool:
        return self.mode != "idle"

    def index_at(self, position: float) -> int:
        """The row of the current track nearest to run time `position`."""
        t = self._track.t
        i = int(np.clip(np.searchsorted(t, position), 0, len(t) - 1))
        if i > 0 and position - t[i - 1] <= t[i] - position:
            i -= 1
        return i

    # --- the thread ------------------------------------------------------------------------------
    def _run(self) -> None:
        while True:
            with self._lock:
                if self._stopped:
                    return
                self._wake.clear()
                timeout = self.tick()
            self._wake.wait(timeout)

    def tick(self) -> float | None:
        """Do what is due now; seconds until the next thing is due (None: until a command).
        Called by the thread (tests call it with a fake clock and no thread)."""
        with self._lock:
            waits = [self._tick(self._now()), self.cursor.due()]
            waits = [w for w in waits if w is not None]
            return max(0.0, min(waits)) if waits else None

    def _tick(self, now: float) -> float | None:
        if self._track is None:
            return None
        if self.mode == "idle":
            if self._redraw:
                self._redraw = False
                self._show(self.clock.position, gap=SCRUB_PERIOD_S if self._scrubbed else 0.0,
                           move_slider=not self._scrubbed)
            return None
        # the loop: [start pose, HOLD_START_S] run [end pose, HOLD_END_S], until IDLE_S idle
        if self._phase != "run" and now < self._deadline:
            return self._deadline - now
        if self._phase in ("delay", "hold_end"):
            if self._phase == "hold_end" and now >= self._idle_at:
                self.mode = "idle"
                self._set_playing(False)
                return None
            self.clock.seek(0.0, now)
            self._show(0.0, gap=0.0)
            self._phase, self._deadline = "hold_start", now + HOLD_START_S
            return HOLD_START_S
        if self._phase == "hold_start":
            self.clock.start(now, 0.0)
            self._phase, self._next_frame, self._n = "run", now, 0
        wait = self._run_frame(now)
        if self.clock.playing:
            return wait
        self._phase, self._deadline = "hold_end", now + HOLD_END_S
        return HOLD_END_S

    def _run_frame(self, now: float) -> float | None:
        pos = self.clock.at(now)
        last = pos >= self.clock.duration
        self._show(pos, gap=0.0 if last else CURSOR_PERIOD_S, with_label=last or self._n % LABEL_EVERY == 0)
        self._n += 1
        if last:
            self.clock.pause(now)
            return None
        period = 1.0 / REPLAY_FPS
        self._next_frame += period
        if self._next_frame < now:                 # behind: no burst to catch up
            self._next_frame = now + period
        return self._next_frame - now

    def _show(self, position: float, gap: float, with_label: bool = True, move_slider: bool = True) -> None:
        tr = self._track
        i = self.index_at(position)
        changes = self.arm.changes(tr.Q[i])
        if self.ghost is not None and tr.Q_ref is not None:
            changes += self.ghost.changes(tr.Q_ref[i])
        more = tr.extra(i) if tr.extra is not None else []
        changes += more
        if tr.label is not None and with_label and self.arm.label is not None:
            text = tr.label(i)
            if text != self.arm.label.text:
                changes.append((self.arm.label, "text", text))
        slider = self.controls.time_change(position) if self.controls is not None and with_label and move_slider else None
        if slider is not None:
            changes.append(slider)
        # each message sent from this thread wakes viser's event loop, and so does the end of an
        # atomic block: a frame of one change goes alone, a frame with none sends nothing
        if len(changes) > 1:
            with self._atomic():
                scene.apply(changes)
        else:
            scene.apply(changes)
        if slider is not None or more:        # (extra may hold GUI changes: a banner)
            self.gui_sent_at = self._now()
        self.frames += 1
        self.shown = (position, i)
        self.cursor.offer(float(tr.t[i]), gap)

    def _send_time(self, t: float) -> None:
        if self._on_time is not None:
            self._on_time(t, True)
            self.gui_sent_at = self._now()

    def _set_playing(self, playing: bool) -> None:
        if self.controls is not None and self.controls.set_playing(playing):
            self.gui_sent_at = self._now()

    def settle(self) -> None:
        """Once stopped: wait until the last GUI update is SETTLE_S old (see SETTLE_S)."""
        left = SETTLE_S - (self._now() - self.gui_sent_at)
        if left > 0:
            time.sleep(left)

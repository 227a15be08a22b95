"""One browser = one Session: its sliders and values, its views, a worker thread and the arm's
replay thread. Sessions share only immutable things (lessons, robots).

Work flows one way. GUI callbacks (async, on viser's event loop, in arrival order) only read
the sliders and post the newest values to the session's Inbox; the worker thread takes the
newest job — stale values are dropped, never queued — runs the linear analysis, redraws the
linear views, then simulates (unless newer values arrived meanwhile) and redraws the rest.
Every callback is guarded: an exception becomes a red notification for this browser only.
A slider's value is taken (clamped, noted, posted) when app/ui/entry.py says so: a drag at once,
a number typed into its box after a pause, never a half-typed one.

The status line is a contract with the browser tests: "Status: computing…" while working,
"Status: up to date · run N" once every view of the N-th completed computation was sent and no
newer values wait (a computation finished while newer values came in stays "computing…").
"""
from __future__ import annotations

import contextlib
import inspect
from collections import deque
import logging
import threading
import time
import traceback
import warnings
from typing import Any, Callable

from app.lessons import Lesson
from app.params import ParamError
from app.page import variants
from app.experiments.registry import get as experiment_type
from app import figures
from app.ui import progress as progress_store
from app.ui import scene
from app.ui.chrome import SLIDER_KEYS_GUARD, STATUS_COMPUTING, STORAGE_KEY, column_widths, status_done
from app.ui.inbox import Inbox
from app.ui.lesson_controls import LessonControls
from app.ui.timeline import SETTLE_S
from app.ui.views import PLOTS, VIEWS, PlotView, View, ViewContext

log = logging.getLogger("armlab.ui")
# A student who leaves while their arm is being posed: the last frames go nowhere, as expected.
warnings.filterwarnings("ignore", message=r"Queued a \w+ on a closed connection", category=UserWarning)

SLOW_SIMULATION_S = 0.15    # a simulation expected to take longer gets the prediction drawn first


class Session:
    """The lab of one browser. Built on connect (on a viser pool thread), closed on disconnect."""

    def __init__(self, client, lessons: dict[str, Lesson], default_lesson: str, sims=None):
        self.client = client
        self.sims = sims                              # app.page.pool.SimPool, or None: simulate here
        self.lessons = lessons
        self.lesson: Lesson | None = None
        self.values: dict[str, float] = {}
        self.kept = progress_store.Progress()       # this browser's progress in the lesson (app/ui/progress.py)
        self.run = 0                                  # computations completed and sent
        self.shown_values: dict[str, float] = {}     # the values of the run on screen
        self._sim_seconds = 0.0                       # recent simulation time (moving average)
        self._drawn_at = -1e9                         # monotonic time of the views' last redraw
        self.stats: deque[dict[str, float]] = deque(maxlen=1000)   # per run: seconds per phase
        self.errors = 0
        self.inbox = Inbox()
        self._views: list[View] = []
        self._lesson_handles: list = []
        self.controls: LessonControls | None = None   # the lesson's sliders and dropdowns
        self._j_eff_md = None
        self._closed = False
        self._framed: tuple[scene.ArmScene, tuple] | None = None   # the arm framed, at the view's size then
        self._build_chrome()
        remembered = self._remembered()
        self.inbox.post_lesson(remembered if remembered in lessons else default_lesson)
        self.worker = threading.Thread(target=self._work, name=f"armlab-session-{client.client_id}",
                                       daemon=True)
        self.worker.start()

    # --- guard: every callback goes through here ---------------------------------------------
    def report(self, exc: BaseException) -> None:
        """Tell this browser (only) that something failed; the session goes on."""
        self.errors += 1
        if not isinstance(exc, ParamError):
            log.error("session %s: %s", self.client.client_id,
                      "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))
        try:
            self.client.add_notification(title="Error", body=f"{exc}", color="red", auto_close_seconds=12.0)
        except Exception:  # the client is gone: nothing to tell
            pass

    def guarded(self, fn: Callable) -> Callable:
        """fn wrapped so that an exception is reported to this browser instead of escaping."""
        if inspect.iscoroutinefunction(fn):
            async def wrapper(*args, **kw):
                try:
                    return await fn(*args, **kw)
                except Exception as exc:
                    self.report(exc)
        else:
            def wrapper(*args, **kw):
                try:
                    return fn(*args, **kw)
                except Exception as exc:
                    self.report(exc)
        wrapper.__name__ = getattr(fn, "__name__", "callback")
        return wrapper

    # --- the parts that stay while lessons change --------------------------------------------
    def _build_chrome(self) -> None:
        gui = self.client.gui
        gui.configure_theme(dark_mode=False, show_logo=False, show_share_button=False,
                            brand_color=(31, 95, 191))
        try:
            width = self.client.camera.image_width
        except AssertionError:            # no camera message yet
            width = 1280
        self.left_width, self.right_width = column_widths(width)
        gui.main_panel.dock_left()
        gui.main_panel.set_width(self.left_width)
        labels = [le.label for le in self.lessons.values()]
        self._id_of_label = {le.label: le.id for le in self.lessons.values()}
        self.picker = gui.add_dropdown("Lesson", options=labels, initial_value=labels[0])
        self.nav = gui.add_button_group("", options=("◀ Previous", "Next ▶"))
        self.status = gui.add_markdown(STATUS_COMPUTING)
        self.progress = gui.add_progress_bar(0.0, animated=True)
        self.keys_guard = gui.add_html(SLIDER_KEYS_GUARD)

        @self.picker.on_update
        @self.guarded
        async def _(event) -> None:
            lesson_id = self._id_of_label.get(self.picker.value)
            if lesson_id is not None and (self.lesson is None or lesson_id != self.lesson.id):
                self.inbox.post_lesson(lesson_id)

        @self.nav.on_click
        @self.guarded
        async def _(event) -> None:
            self.go(-1 if self.nav.value.startswith("◀") else +1)

    def go(self, step: int) -> None:
        """Previous (−1) / next (+1) lesson in the course's order."""
        ids = list(self.lessons)
        i = ids.index(self.lesson.id) if self.lesson else 0
        j = i + step
        if not 0 <= j < len(ids):
            self.client.add_notification(title="Lessons", body="This is the " +
                                         ("first" if j < 0 else "last") + " lesson.",
                                         auto_close_seconds=4.0)
            return
        self.inbox.post_lesson(ids[j])

    def _remembered(self) -> str | None:
        """The last lesson this browser opened (its localStorage), if it answers in time."""
        return self._read_storage(STORAGE_KEY)

    def _read_storage(self, key: str) -> str | None:
        """An item of this browser's localStorage (None if absent or if it does not answer in time)."""
        try:
            return self.client.local_storage.get_item(key, timeout=1.5)
        except Exception:
            return None

    def _save_progress(self, lesson_id: str) -> None:
        """Write the lesson's progress (values, exercises done, answers typed) to the browser."""
        if self.lesson is None or lesson_id != self.lesson.id or self._closed:
            return
        with contextlib.suppress(Exception):
            self.client.local_storage.set_item(progress_store.key(lesson_id), progress_store.encode(self.kept))

    def reset_lesson(self) -> None:
        """Forget this browser's progress in the lesson and open it afresh."""
        if self.lesson is None:
            return
        lesson_id = self.lesson.id
        with contextlib.suppress(Exception):
            self.client.local_storage.remove_item(progress_store.key(lesson_id))
        self.kept = progress_store.Progress()
        self.inbox.post_lesson(lesson_id)

    def restore_layout(self) -> None:
        """Build the lesson's page anew, with the values and progress this browser keeps: the
        panes come back as the lesson places them. (A pane dragged onto the other merges their
        tabs, and viser's "Reset Panel Layout" does not split them again: placing the panels
        anew does not either, new panels do.)"""
        if self.lesson is not None:
            self.inbox.post_lesson(self.lesson.id)

    def _set_status(self, text: str, progress: float | None = None) -> None:
        if self.status.content != text:
            self.status.content = text
        if progress is not None and self.progress.value != progress:
            self.progress.value = progress
            self.progress.animated = progress < 100.0

    # --- the worker ----------------------------------------------------------------------------
    def _work(self) -> None:
        while True:
            job = self.inbox.take()
            if job is None or self._closed:
                return
            kind, payload = job
            try:
                if kind == "lesson":
                    self._open(payload)
                else:
                    self.compute(*payload)
            except Exception as exc:
                self.report(exc)
                with contextlib.suppress(Exception):
                    self._set_status(f"Status: error · run {self.run}", 100.0)

    def compute(self, lesson_id: str, values: dict[str, float]) -> bool:
        """Analyse, draw, simulate, draw; False when newer values made this one stale. The
        page's simulation and its views' variants go to one Batch: with a simulation pool they
        run in other processes while the linear views draw."""
        if self.lesson is None or lesson_id != self.lesson.id:
            return False                                  # values of a lesson left meanwhile
        t0 = time.perf_counter()
        self._set_status(STATUS_COMPUTING, 10.0)
        etype = experiment_type(self.lesson.scenario.experiment)
        exp = etype.from_lesson(self.lesson, values)
        batch = variants.Batch(self.sims, stale=lambda: self.inbox.pending() or self._closed)
        try:
            batch.submit([(exp, None)])
            a = etype.analyse(exp)
            batch.submit([job for view in self._views for job in view.variants(a)])
            for view in self._views:
                view.linear(a)
            self._show_j_eff(a)
            self._drawn_at = time.monotonic()
            t1 = time.perf_counter()
            if self.inbox.pending():
                return False
            self._set_status(STATUS_COMPUTING, 50.0)
            if not batch.collect():
                return False
            s = etype.simulation(a, *batch.result(exp))
        finally:
            batch.cancel()                                # no-ops once they ran
        t2 = time.perf_counter()
        self._sim_seconds = 0.5 * self._sim_seconds + 0.5 * (t2 - t1)
        for view in self._views:          # the replay rewinds: the plots drawn next carry the cursor at 0
            view.new_run()
        with batch.drawing():
            for view in self._views:
                view.simulated(a, s)
        self._drawn_at = time.monotonic()
        self.run += 1
        self.shown_values = dict(values)
        self.kept.values = dict(values)
        self._save_progress(lesson_id)
        if self.inbox.pending():      # newer values came while these were drawn: not up to date yet
            self._set_status(STATUS_COMPUTING, 90.0)
        else:
            self._set_status(status_done(self.run), 100.0)
        self.client.flush()
        t3 = time.perf_counter()
        self.stats.append({"linear": t1 - t0, "simulate": t2 - t1, "draw": t3 - t2, "total": t3 - t0,
                           "jobs": len(batch.jobs)})
        return True

    def _show_j_eff(self, a) -> None:
        if self._j_eff_md is not None:
            sl = self.lesson.slider("J_eff")
            text = figures.j_eff_note(a, sl.scale, sl.unit)
            if self._j_eff_md.content != text:
                self._j_eff_md.content = text

    # --- lessons -------------------------------------------------------------------------------
    def _open(self, lesson_id: str) -> None:
        """Replace the page's lesson (ids come from the picker: looked up, never used as paths)."""
        lesson = self.lessons.get(lesson_id)
        if lesson is None:
            raise ParamError(f"no lesson {lesson_id!r}")
        self._teardown_lesson()
        self.lesson = lesson
        self.kept = progress_store.decode(lesson, self._read_storage(progress_store.key(lesson.id)))
        self.values = {**lesson.initial_values(), **self.kept.values}
        self.picker.value = lesson.label
        with contextlib.suppress(Exception):
            self.client.local_storage.set_item(STORAGE_KEY, lesson.id)
        self._build_lesson(lesson)
        self.compute(lesson.id, self.values)

    def _build_lesson(self, lesson: Lesson) -> None:
        gui = self.client.gui
        self.controls = LessonControls(self.client, lesson, self.values, guarded=self.guarded,
                                       post=lambda: self.inbox.post_values(lesson.id, self.values))
        container = gui.add_folder(None)
        self._lesson_handles.append(container)
        groups: dict[str, Any] = {}
        with container:
            # the exercise being worked on, with its live state, above the sliders it asks for
            focus = gui.add_markdown("")
            for spec in lesson.sliders:
                if spec.group not in groups:
                    groups[spec.group] = gui.add_folder(spec.group)
                with groups[spec.group]:
                    self.controls.add_slider(spec)
                    if spec.name == "J_eff":
                        self._j_eff_md = gui.add_markdown("")
            for choice in lesson.choices:
                if choice.group not in groups:
                    groups[choice.group] = gui.add_folder(choice.group)
                with groups[choice.group]:
                    self.controls.add_choice(choice)
        plots = [v for v in lesson.views if v in PLOTS]
        top = gui.add_panel()
        top.dock_right()
        top.set_width(self.right_width)
        bottom = gui.add_panel()
        bottom.dock_below(top)
        self._lesson_handles += [top, bottom]
        with bottom.add_tab("Lesson"):
            where = ("Beyond the course's notes, after its chapter II" if lesson.chapter.startswith("III")
                     else f"Course chapter {lesson.chapter}")
            gui.add_markdown(f"### {lesson.title}\n\n*{where}*\n\n{lesson.body}")
        panel_of = {name: (top if i == 0 else bottom) for i, name in enumerate(plots)}
        placed: set[str] = set()

        @contextlib.contextmanager
        def plot_tab(title: str):
            """The next plot view's tab: the first plot alone on top, the others below."""
            name = next(n for n in plots if n not in placed)
            placed.add(name)
            with panel_of[name].add_tab(title):
                yield

        @contextlib.contextmanager
        def controls():
            with container:
                yield

        ctx = ViewContext(self.client, lesson, controls, plot_tab, on_camera=self._frame_camera,
                          simulation_is_slow=lambda: self._sim_seconds > SLOW_SIMULATION_S,
                          set_values=lambda values: self.set_values(lesson.id, values),
                          show_time=self._show_time, progress=self.kept, show_focus=lambda text: _set_md(focus, text),
                          save_progress=lambda: self._save_progress(lesson.id))
        # plots in the lesson's order (the first one alone on top), then the rest
        for name in plots + [v for v in lesson.views if v not in PLOTS]:
            self._views.append(VIEWS[name](ctx))
        with container:
            relayout = gui.add_button("Restore the layout", hint="Put the charts and the lesson text back "
                                      "in their two panes (after a pane was dragged onto the other); "
                                      "the values and the exercises done stay")
            relayout.on_click(self.guarded(lambda _event: self.restore_layout()))
            reset = gui.add_button("Reset this lesson",
                                   hint="Forget the values and the exercises done in this lesson (this browser)")
            reset.on_click(self.guarded(lambda _event: self.reset_lesson()))

    def set_values(self, lesson_id: str, values: dict[str, float]) -> None:
        """Move several sliders of lesson `lesson_id` at once (a view's tuning action, SI values)
        and post one computation (app/ui/lesson_controls.py)."""
        if self.controls is not None and self.lesson is not None and lesson_id == self.lesson.id:
            self.controls.set_values(values)

    def _show_time(self, t: float | None, send: bool = True) -> None:
        """The time the arm shows: every plot with time axes moves its cursor there (the replay
        thread calls this, throttled; app/ui/timeline.py)."""
        for view in list(self._views):
            if isinstance(view, PlotView) and view.time_axes:
                view.cursor(t, send)

    def _frame_camera(self, arm: scene.ArmScene) -> None:
        """Aim the camera at the arm for the 3D view's size. The size the browser reports may be
        one taken while the panels were still docking: when a later camera message brings another
        size, the arm is framed again (a student's orbit or zoom keeps the size and is left alone)."""
        cam = self.client.camera
        try:
            w, h, fov = cam.image_width, cam.image_height, cam.fov
        except AssertionError:            # no camera message yet
            w, h, fov = 1280, 800, 0.87
        first = self._framed is None
        self._framed = (arm, (w, h))
        if first:
            cam.on_update(self.guarded(self._camera_moved))
        log.debug("camera %s x %s, fov %s", w, h, fov)
        if fov > 3.2:                      # degrees, whatever the client sent
            fov = fov * 3.141592653589793 / 180
        docked = self.left_width + self.right_width
        if w > docked + 200:               # the size before the panels docked
            w -= docked
        centre, radius = arm.extent()
        scene.frame_camera(cam, centre, radius, fov, max(0.3, w / max(h, 1)), getattr(arm, "facing", None))

    def _camera_moved(self, cam) -> None:
        framed = self._framed
        if framed is None or self._closed:
            return
        arm, size = framed
        if (cam.image_width, cam.image_height) != size and arm in [getattr(v, "arm", None) for v in self._views]:
            self._frame_camera(arm)

    def _teardown_lesson(self) -> None:
        for view in self._views:          # every thread stops before any element goes …
            with contextlib.suppress(Exception):
                view.close()
        for view in self._views:          # … and its last GUI updates have reached the page
            if hasattr(view, "replay"):
                view.replay.settle()
        left = SETTLE_S - (time.monotonic() - self._drawn_at)   # so have the views' own (timeline.SETTLE_S)
        if left > 0:
            with contextlib.suppress(Exception):
                self.client.flush()
            time.sleep(left)
        for view in self._views:
            with contextlib.suppress(Exception):
                view.remove()
        for h in reversed(self._lesson_handles):
            with contextlib.suppress(Exception):
                h.remove()
        if self.controls is not None:
            self.controls.close()                     # a timer still due finds it closed
        self._views, self._lesson_handles, self.controls, self._j_eff_md = [], [], None, None

    # --- end -------------------------------------------------------------------------------------
    def slider(self, name: str):
        """The slider (or dropdown) of parameter `name` in the current lesson (tests drive it)."""
        return self.controls.handles[name]

    @property
    def views(self) -> list[View]:
        return list(self._views)

    def threads(self) -> list[threading.Thread]:
        out = [self.worker]
        out += [v.replay.thread for v in self._views if hasattr(v, "replay")]
        return out

    def close(self, timeout: float = 3.0) -> None:
        """The browser left: stop the threads, drop every handle (the client's elements died with
        its connection, so nothing is sent)."""
        self._closed = True
        threads = self.threads()
        self.inbox.close()
        for view in self._views:
            with contextlib.suppress(Exception):
                view.close()
        for t in threads:
            if t is not threading.current_thread():
                t.join(timeout)
        if self.controls is not None:
            self.controls.close()
        self._views, self._lesson_handles, self.controls = [], [], None


def _set_md(md, text: str) -> None:
    """Send a Markdown element's text only when it changed."""
    if md.content != text:
        md.content = text

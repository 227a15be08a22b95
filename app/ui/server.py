"""The class server: one viser server, one Session per connected browser.

    lab = LabServer().start(lesson_id=None, host="127.0.0.1", port=8080)
    lab.port, lab.url, lab.sessions   # {client_id: Session}
    lab.stop()

Binds 127.0.0.1 unless told otherwise (viser's default, 0.0.0.0, would serve every network
the machine is on, without a login). Beyond loopback `armlab serve` asks a join code
(app.ui.join): only a browser that brings it gets a page, a websocket, a session. The port is checked before viser starts, because viser
silently moves to the next free port: a busy port is a PortInUse error naming it.
"""
from __future__ import annotations

import errno
import socket
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from app import LESSONS_DIR
from app.lessons import Lesson, LessonError, load_lessons


class PortInUse(OSError):
    """The requested port is taken (by another server, or another armlab)."""


class Terminate(KeyboardInterrupt):
    """SIGTERM (a service manager, Kubernetes): drain, then stop — where Ctrl+C stops at once."""


def check_port_free(host: str, port: int) -> None:
    """Raise PortInUse if nothing could listen on (host, port) right now. Port 0 is always
    free (the system picks one)."""
    if port == 0:
        return
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        # as asyncio's server does: a port in TIME_WAIT is free, one with a listener is not
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                why = "is already in use" if exc.errno == errno.EADDRINUSE else "is not allowed"
                raise PortInUse(exc.errno, f"port {port} on {host} {why}: stop the other server or "
                                           f"choose another port with --port") from None
            raise


@dataclass
class RunningLab:
    """A started lab. sessions: the live sessions by viser client id."""

    server: object
    host: str
    port: int
    lessons: dict[str, Lesson]
    default_lesson: str
    sims: object = None                  # app.page.pool.SimPool or None
    sessions: dict = field(default_factory=dict)
    join_code: str | None = None         # None: no code asked (loopback, or --open)
    gate: object = None                  # app.ui.gate.PortGate: health, draining, the join code
    trimmer: object = None               # app.memory.Trimmer: memory back after students leave

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        return f"http://{host}:{self.port}"

    @property
    def join_url(self) -> str:
        """The address to give the class: with the join code when one is asked."""
        return self.url + ("" if self.join_code is None else f"/?code={self.join_code}")

    def stop(self) -> None:
        if self.trimmer is not None:
            self.trimmer.cancel()
        for s in list(self.sessions.values()):
            s.close()
        self.sessions.clear()
        self.server.stop()
        if self.sims is not None:
            self.sims.close()

    def drain(self, grace: float) -> int:
        """Stop taking students (a new websocket and /healthz answer 503) and wait up to `grace`
        seconds for the connected ones to leave; how many were still connected."""
        self.gate.draining = True
        deadline = time.monotonic() + grace
        while self.connected() and time.monotonic() < deadline:
            time.sleep(0.1)
        return self.connected()

    def connected(self) -> int:
        """Students whose websocket is still open (viser forgets a client as soon as its socket
        closes; its session may take a moment longer to be closed)."""
        return len(set(self.sessions) & set(self.server.get_clients()))

    def wait(self, grace: float = 0.0, say=lambda text: None) -> None:
        """Serve until Ctrl+C (stop at once) or Terminate (drain for up to `grace` s, then stop;
        a second signal stops at once). say: where the drain is reported."""
        try:
            while True:
                time.sleep(3600)
        except Terminate:
            n = self.connected()
            if n and grace > 0:
                say(f"armlab: stopping: no new students; waiting up to {grace:g} s for {n} connected")
                try:
                    left = self.drain(grace)
                    say(f"armlab: {left} student(s) still connected at the end of the grace period" if left
                        else "armlab: every student has left")
                except KeyboardInterrupt:
                    pass
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()


class LabServer:
    """Loads and checks every lesson at construction (a malformed file raises LessonError)."""

    def __init__(self, lessons_dir: Path = LESSONS_DIR, sim_processes: int | None = None):
        """sim_processes: worker processes for the simulations (None: pool.default_processes();
        0: simulate in the sessions' own threads)."""
        from app.page.pool import default_processes
        from app.memory import limit_arenas

        limit_arenas()                         # before the server's threads: see app/memory.py
        self.lessons_dir = Path(lessons_dir)
        self.lessons = load_lessons(self.lessons_dir)
        self.sim_processes = default_processes() if sim_processes is None else sim_processes

    def warm_up(self) -> None:
        """Compute each lesson once at its initial values, so that the first student does not pay
        for first-use costs (robot sampling, plotly's JSON encoder, python-control)."""
        from app.experiments.registry import get
        from app.experiments.joint_step import plots
        from app import figures

        for lesson in self.lessons.values():
            etype = get(lesson.scenario.experiment)
            a = etype.analyse(etype.from_lesson(lesson, lesson.initial_values()))
            s = etype.simulation(a, *etype.run_job(a.exp))
            if etype.name != "joint-step":
                continue
            figures.to_json(figures.step_response_spec(plots.step_plot(a, s)))
            for gain in ("Kp", "Kd"):
                figures.to_json(figures.root_locus_spec(plots.locus_plot(a, gain)))
            figures.to_json(figures.bode_spec(a.bode, a.stable))
            figures.placeholder("").to_json()      # plotly's own encoder, for the first page

    def start(self, lesson_id: str | None = None, host: str = "127.0.0.1", port: int = 8080,
              warm_up: bool = True, join_code: str | None = None) -> RunningLab:
        """join_code: the code a browser must bring (app.ui.join; None: none asked — what
        app.ui.join.code_for gives for loopback or --open)."""
        import viser

        from app.memory import Trimmer
        from app.ui.session import Session

        if lesson_id is None:
            lesson_id = next(iter(self.lessons))
        if lesson_id not in self.lessons:
            raise LessonError(f"no lesson {lesson_id!r}; lessons: {', '.join(self.lessons)}")
        check_port_free(host, port)
        sims = None
        if self.sim_processes > 0:
            from app.page.pool import SimPool

            from app.experiments.registry import get

            sims = SimPool(self.sim_processes)
            jobs = [(get(le.scenario.experiment).from_lesson(le, le.initial_values()), None)
                    for le in self.lessons.values()]
            warming = threading.Thread(target=sims.warm_up, args=(jobs,), daemon=True)
            warming.start()                    # the workers start while this process warms up
        if warm_up:
            self.warm_up()
        if sims is not None:
            warming.join()
        from app.ui import gate as http_gate
        from app.ui.join import JoinGate

        front = http_gate.PortGate(None if join_code is None else JoinGate(join_code))
        try:
            check_port_free(host, port)
            http_gate.guard(port, front)
            server = viser.ViserServer(host=host, port=port, label="armlab", verbose=False)
        except BaseException:
            if sims is not None:
                sims.close()
            raise
        finally:
            http_gate.release(port)           # viser is serving (or failed): its serve() holds the gate
        bound = server.get_port()
        if port != 0 and bound != port:      # taken between the check and the bind
            server.stop()
            if sims is not None:
                sims.close()
            raise PortInUse(errno.EADDRINUSE, f"port {port} on {host} is already in use")
        lab = RunningLab(server, host, bound, self.lessons, lesson_id, sims=sims, join_code=join_code, gate=front)
        trimmer = lab.trimmer = Trimmer()
        front.students = lambda: len(lab.sessions)
        lock = threading.Lock()
        gone: set[int] = set()

        @server.on_client_connect
        def _(client) -> None:
            session = Session(client, self.lessons, lab.default_lesson, sims=sims)
            with lock:
                if client.client_id not in gone:
                    lab.sessions[client.client_id] = session
                    return
            session.close()                    # it left while we were building its page

        @server.on_client_disconnect
        def _(client) -> None:
            with lock:
                session = lab.sessions.pop(client.client_id, None)
                if session is None:
                    gone.add(client.client_id)
            if session is not None:
                session.close()
                trimmer.soon()                 # what the student left, back to the system

        return lab

"""The recording's channels live over the Foxglove WebSocket protocol (foxglove-sdk's server), so
Foxglove Studio or Lichtblick shows the map, roadmap, plan and robots while they drive
(docs/ros.md, "Watching live").

:class:`LiveChannels` is the server: one channel per topic of :mod:`robot_link.recording`, CDR
with the ``ros2msg`` schema; a latched topic's last message is sent again every
:data:`LATCH_PERIOD` seconds, for the clients that subscribe later (the SDK's server has no
latching, and a callback on subscribe would hold the GIL against the server's own threads). :class:`SessionStream` follows a session of the interface (anything with
``subscribe(listener)``, ``state`` and ``map``, :class:`eltlvis_web.session.Session`): at every
change it publishes the scene and plays its runs (simulated, live or the team's) in real time.
The server listens on loopback only: the protocol carries no token (docs/security.md).
"""

from __future__ import annotations

import sys
import threading
import time
from typing import Any, Callable

import foxglove

from robot_link import messages as msg
from robot_link.cdr import Codec
from robot_link.messages import Message
from robot_link.recording import ROBOT, Recording, Topic, state_recording

LOOPBACK = "127.0.0.1"
TOPICS = (Topic("/map", msg.OCCUPANCY_GRID, True), Topic("/roadmap", msg.MARKER_ARRAY, True),
          Topic("/ltlvis", msg.MARKER_ARRAY, True), Topic("/plan", msg.PATH, True),
          Topic(f"/{ROBOT}/pose", msg.POSE_STAMPED), Topic("/tf", msg.TF_MESSAGE),
          Topic("/replans", msg.STRING), Topic("/monitor", msg.STRING))
"""The channels every session has, advertised from the start (a channel made later is announced
to clients as it is made; one that subscribes at once may find the SDK's server not ready for it)."""
LATCH_PERIOD = 2.0
"""Seconds between two sends of the latched topics."""
SCENE = frozenset({"map", "roadmap", "spec", "plan", "run", "execution", "team_run"})
"""The session's changes that change what the channels show."""


class LiveChannels:
    """A Foxglove WebSocket server on ``127.0.0.1:port`` (0: a free port) with the recording topics."""

    def __init__(self, port: int = 8765) -> None:
        self.codec = Codec()
        self.context = foxglove.Context()
        self.channels: dict[str, foxglove.Channel] = {}
        self.topics: dict[str, Topic] = {}
        self.latched: dict[str, bytes] = {}
        self._lock = threading.Lock()
        self.server = foxglove.start_server(name="eltlvis", host=LOOPBACK, port=port, context=self.context)
        for topic in TOPICS:
            self.channel(topic)

    @property
    def port(self) -> int:
        return self.server.port

    def channel(self, topic: Topic) -> foxglove.Channel:
        """The channel of ``topic``, made (and advertised to the clients) on first use."""
        with self._lock:
            channel = self.channels.get(topic.name)
            if channel is None:
                schema = foxglove.Schema(name=topic.typename, encoding="ros2msg",
                                         data=self.codec.schema(topic.typename).encode())
                channel = foxglove.Channel(topic.name, schema=schema, message_encoding="cdr", context=self.context)
                self.channels[topic.name] = channel
                self.topics[topic.name] = topic
            return channel

    def publish(self, topic: Topic, message: Message) -> None:
        """Send ``message`` on ``topic``; a latched topic keeps it for :meth:`resend_latched`."""
        data = self.codec.serialize(topic.typename, message)
        channel = self.channel(topic)
        if topic.latched:
            self.latched[topic.name] = data
        channel.log(data, log_time=time.time_ns())

    def resend_latched(self) -> None:
        """Send each latched topic's last message again, for the clients that subscribed since."""
        for name, data in list(self.latched.items()):
            self.channels[name].log(data, log_time=time.time_ns())

    def close(self) -> None:
        """Close the channels, then stop the server."""
        with self._lock:
            for channel in self.channels.values():
                channel.close()
            self.channels.clear()
        self.server.stop()


class SessionStream:
    """Publish a session's scene and play its runs on ``live`` as the session changes."""

    def __init__(self, session: Any, live: LiveChannels) -> None:
        self.session = session
        self.live = live
        self._generation = 0
        self._wake = threading.Condition()
        self._closed = False
        self._unsubscribe = session.subscribe(self._changed)
        self._thread = threading.Thread(target=self._play, name="foxglove-stream", daemon=True)
        self._thread.start()

    def _changed(self, changed: set[str]) -> None:
        if changed & SCENE:
            with self._wake:
                self._generation += 1
                self._wake.notify_all()

    def _recording(self) -> Recording:
        st = self.session.state
        return state_recording(st.roadmap, self.session.map, st.spec, st.plan, st.run, st.execution, st.team_run)

    def _play(self) -> None:
        """Publish the current recording, its timed messages at their times from now; start again
        from the beginning whenever the session changes what is shown."""
        generation = -1
        while True:
            with self._wake:
                while generation == self._generation and not self._closed:
                    if not self._wake.wait(timeout=LATCH_PERIOD):
                        self.live.resend_latched()
                if self._closed:
                    return
                generation = self._generation
            recording = self._recording()
            for topic in recording.topics.values():
                self.live.channel(topic)
            began = resent = time.monotonic()
            for t, name, message in recording.in_order():
                with self._wake:
                    while not self._closed and generation == self._generation and time.monotonic() - began < t:
                        self._wake.wait(timeout=min(LATCH_PERIOD, t - (time.monotonic() - began)))
                        if time.monotonic() - resent > LATCH_PERIOD:
                            self.live.resend_latched()
                            resent = time.monotonic()
                    if self._closed or generation != self._generation:
                        break
                self.live.publish(recording.topics[name], message)

    def start(self) -> None:
        """Publish what the session shows now."""
        self._changed(set(SCENE))

    def close(self) -> None:
        self._unsubscribe()
        with self._wake:
            self._closed = True
            self._wake.notify_all()
        self._thread.join(5)


def stream_session(session: Any, port: int = 8765) -> Callable[[], None]:
    """Serve ``session`` on ``ws://127.0.0.1:port`` for Foxglove (its URL on stderr); returns
    the function that stops it."""
    live = LiveChannels(port)
    stream = SessionStream(session, live)
    stream.start()
    print(f"foxglove: ws://{LOOPBACK}:{live.port} (open it in Foxglove: Open connection → Foxglove WebSocket)",
          file=sys.stderr, flush=True)

    def close() -> None:
        stream.close()
        live.close()

    return close

"""surfzone's Python SDK: couple a wave model to a surfzone SPH server, and submit jobs to it.

Built on the Rust SDK (``surfzone-client``), so Python and Rust peers share one implementation
of the protocol's rules, timeouts and errors. The calls have the shape preCICE users know::

    import surfzone
    p = surfzone.Participant.connect("http://127.0.0.1:50051", 10.0)
    opened = p.open_session(scene_xml, {}, "my-model", 30.0)
    p.handshake(constants=opened.constants, tick_seconds=0.01, window_ticks=5,
                end_tick=700, feedback={0: [0.5]})
    while p.is_coupling_ongoing():
        t0, t1 = p.window_span()
        for z in p.zones():
            p.write_zone(z.zone, [surfzone.ZoneSample(tick=t, eta=..., u=..., w=...)
                                  for t in range(t0, t1 + 1)])
        out = p.advance()     # out.feedback[zone].eta, out.gauges["name"]
    p.finalize()

See docs/coupling-guide.md in the surfzone repository.
"""

from ._surfzone import (
    ConnectError,
    Constants,
    Error,
    HandshakeReply,
    Job,
    Jobs,
    OpenedSession,
    Participant,
    ProtocolError,
    RecordedWindow,
    Recording,
    RefusedError,
    SessionState,
    TimeoutError,
    WindowOutput,
    ZoneDiagnostics,
    ZoneFeedback,
    ZoneLayout,
    ZoneSample,
    __version__,
    replay,
    server_url,
)

__all__ = [
    "ConnectError",
    "Constants",
    "Error",
    "HandshakeReply",
    "Job",
    "Jobs",
    "OpenedSession",
    "Participant",
    "ProtocolError",
    "RecordedWindow",
    "Recording",
    "RefusedError",
    "SessionState",
    "TimeoutError",
    "WindowOutput",
    "ZoneDiagnostics",
    "ZoneFeedback",
    "ZoneLayout",
    "ZoneSample",
    "__version__",
    "replay",
    "server_url",
]

"""The Python SDK against a running `surfzone serve`: the example peer couples the bundled box
over gRPC and zenoh and SPH carries its wave; Python's windows give the same SPH feedback bit
for bit as the Rust SDK sending the same windows; bad input and a missing or vanished server
each give a clear exception within the call's timeout."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

import surfzone

H, T = 0.05, 1.3


@pytest.mark.parametrize("transport", ["grpc", "zenoh"])
def test_the_example_peer_drives_the_box_and_sph_carries_its_wave(airy_runs, transport):
    code, out, err = airy_runs[f"python-{transport}"]
    assert code == 0, err
    s = json.loads(out)
    assert s["transport"] == transport
    # 3 periods of 1.3 s in windows of 0.05 s: the 1-period ramp, then 2 periods of the full
    # wave; the heights are over the last period.
    assert s["windows"] == 78
    assert s["sph_steps"] > 0
    h = s["sph_height_last_period_m"]["m1"]
    # The middle gauge (0.99 m, half a wavelength in) carries the peer's wave within 10 % in
    # height: the bound; the reduced coupled_oneway validation holds 15 % at
    # H/dp 2.5 on the same box and sees 2 %.
    assert abs(h - H) / H < 0.10, s


def blank(zone: surfzone.ZoneLayout, tick: int) -> surfzone.ZoneSample:
    n = int(np.prod(zone.velocity_shape))
    return surfzone.ZoneSample(tick, np.zeros(zone.eta_xi.size), np.zeros(n), np.zeros(n))


def wave_sample(zone: surfzone.ZoneLayout, tick: int, dt: float) -> surfzone.ZoneSample:
    """A small progressive-looking forcing, ramped: enough to move SPH's surface."""
    t = tick * dt
    ramp = min(t / 0.3, 1.0)
    eta = 0.01 * ramp * np.sin(2 * np.pi * t / T - 3.2 * zone.eta_xi)
    n_xi, n_s, n_z = zone.velocity_shape
    u = np.full((n_xi, n_s, n_z), 0.05 * ramp * np.sin(2 * np.pi * t / T))
    w = np.zeros((n_xi, n_s, n_z))
    return surfzone.ZoneSample(tick, eta, u, w)


def open_box(p, coupled_box, end_tick=50, feedback=None):
    opened = p.open_session(coupled_box, {}, "pytest", 60.0)
    p.handshake(constants=opened.constants, tick_seconds=0.01, window_ticks=5, end_tick=end_tick,
                feedback=feedback or {0: [0.5, 1.0]})
    return opened


def test_python_and_rust_sending_the_same_windows_get_bit_identical_feedback(server, coupled_box, tmp_path):
    rec = tmp_path / "windows.rec"
    p = surfzone.Participant.connect(server.url, 60.0)
    p.record_to(str(rec))
    open_box(p, coupled_box, end_tick=60)
    sent, got = [], []
    while p.is_coupling_ongoing():
        t0, t1 = p.window_span()
        z = p.zones()[0]
        samples = [wave_sample(z, t, 0.01) for t in range(t0, t1 + 1)]
        p.write_zone(z.zone, samples)
        sent.append(samples)
        got.append(p.advance())
    p.finalize()
    # The recording holds what Python handed over, bit for bit.
    recording = surfzone.Recording.read(str(rec))
    assert len(recording.windows) == len(sent) == 12
    for w, samples in zip(recording.windows, sent):
        for a, b in zip(w.zones[0], samples):
            assert a.tick == b.tick
            for f in ("eta", "u", "w"):
                assert getattr(a, f).tobytes() == getattr(b, f).tobytes()
    # The Rust SDK sends the same windows to a fresh session of the same scene.
    again = surfzone.replay(server.url, coupled_box, recording, 60.0)
    assert len(again) == len(got)
    moved = 0.0
    for a, b in zip(got, again):
        assert a.gauges == b.gauges  # floats compared exactly
        for zone, fa in a.feedback.items():
            fb = b.feedback[zone]
            for f in ("xi", "eta", "u_surface", "w_surface"):
                assert getattr(fa, f).tobytes() == getattr(fb, f).tobytes(), (a.window, f)
            moved = max(moved, float(np.abs(fa.u_surface).max()))
    assert moved > 1e-4, "the forcing moved SPH's surface: the comparison compares something"


def test_a_nan_in_a_sample_is_refused_naming_its_place(server, coupled_box):
    p = surfzone.Participant.connect(server.url, 30.0)
    open_box(p, coupled_box)
    z = p.zones()[0]
    bad = blank(z, 0)
    u = bad.u.copy()
    u[3] = np.nan
    p.write_zone(0, [surfzone.ZoneSample(0, bad.eta, u, bad.w), blank(z, 5)])
    with pytest.raises(surfzone.RefusedError) as e:
        p.advance()
    assert e.value.code == "InvalidArgument"
    assert "samples[0].u[3]" in e.value.message and "NaN" in e.value.message
    # The session is still usable: the window sent again, right, runs.
    p.write_zone(0, [blank(z, 0), blank(z, 5)])
    assert p.advance().window == 0
    p.finalize()


def test_a_wrong_array_size_is_refused_with_the_layouts_size(server, coupled_box):
    p = surfzone.Participant.connect(server.url, 30.0)
    open_box(p, coupled_box)
    z = p.zones()[0]
    n = int(np.prod(z.velocity_shape))
    p.write_zone(0, [surfzone.ZoneSample(0, np.zeros(z.eta_xi.size), np.zeros(n - 1), np.zeros(n)), blank(z, 5)])
    with pytest.raises(surfzone.RefusedError) as e:
        p.advance()
    assert e.value.code == "InvalidArgument"
    assert f"{n - 1} values, the layout has {n}" in e.value.message
    p.finalize()


def test_a_server_that_is_not_there_is_a_connect_error_within_the_timeout():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t = time.monotonic()
    with pytest.raises(surfzone.ConnectError) as e:
        surfzone.Participant.connect(f"127.0.0.1:{port}", 3.0)
    assert time.monotonic() - t < 3.0 + 1.0
    assert "cannot connect" in str(e.value)
    with pytest.raises(surfzone.ConnectError):
        surfzone.Jobs.connect(f"http://127.0.0.1:{port}/", 3.0)


def test_a_server_that_vanishes_mid_run_is_an_error_within_the_timeout(own_server, coupled_box):
    p = surfzone.Participant.connect(own_server.url, 5.0)
    open_box(p, coupled_box)
    z = p.zones()[0]
    p.write_zone(0, [blank(z, 0), blank(z, 5)])
    p.advance()
    own_server.kill()
    p.write_zone(0, [blank(z, 5), blank(z, 10)])
    t = time.monotonic()
    with pytest.raises(surfzone.Error) as e:
        p.advance()
    assert time.monotonic() - t < 5.0 + 1.0
    assert e.value.message
    with pytest.raises((surfzone.ConnectError, surfzone.TimeoutError)):
        p.reconnect()


def test_calls_out_of_order_and_bad_arguments_are_clear(server, coupled_box):
    with pytest.raises(ValueError, match="timeout must be a positive"):
        surfzone.Participant.connect(server.url, -1.0)
    with pytest.raises(TypeError, match="got a string"):
        surfzone.ZoneSample(0, "1,2", [0.0])
    p = surfzone.Participant.connect(server.url, 30.0)
    opened = p.open_session(coupled_box, {}, "pytest", 30.0)
    c = opened.constants
    assert (c.g, c.depth, c.swl, c.datum) == (9.81, 0.3, 0.31, "bed")
    wrong = surfzone.Constants(g=9.80665, rho0=c.rho0, depth=c.depth, swl=c.swl, datum=c.datum)
    with pytest.raises(surfzone.RefusedError) as e:
        p.handshake(constants=wrong, tick_seconds=0.01, window_ticks=5, end_tick=10)
    assert "g" in e.value.message
    p.handshake(constants=c, tick_seconds=0.01, window_ticks=5, end_tick=10)
    z = p.zones()[0]
    for _ in range(2):
        t0, t1 = p.window_span()
        p.write_zone(0, [blank(z, t0), blank(z, t1)])
        p.advance()
    assert not p.is_coupling_ongoing()
    with pytest.raises(surfzone.ProtocolError, match="after the last window"):
        p.advance()
    assert p.finalize().status == "closed"
    with pytest.raises(surfzone.ProtocolError, match="finalized"):
        p.state()


def test_samples_take_lists_other_dtypes_and_any_shape():
    s = surfzone.ZoneSample(3, [0.1, 0.2], np.arange(6, dtype=np.float32).reshape(2, 3), None)
    assert s.tick == 3
    assert s.eta.dtype == np.float64 and list(s.eta) == [0.1, 0.2]
    assert list(s.u) == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert s.w.size == 0
    f = np.arange(12.0).reshape(3, 4)[:, ::2]  # not contiguous
    assert list(surfzone.ZoneSample(0, [], f).u) == [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]


def test_an_iterated_window_gives_the_run_of_its_accepted_samples(server, coupled_box):
    """Implicit coupling from Python: window 0 kept at its start (advance(checkpoint=True)),
    run still, then again with a wave (iterate); window 1 accepts. A session sent only the
    accepted samples answers the same, bit for bit."""
    a = surfzone.Participant.connect(server.url, 60.0)
    open_box(a, coupled_box, end_tick=20)
    z = a.zones()[0]
    s0 = a.window_span()
    a.write_zone(0, [blank(z, t) for t in range(s0[0], s0[1] + 1)])
    first = a.advance(checkpoint=True)
    a.write_zone(0, [wave_sample(z, t, 0.01) for t in range(s0[0], s0[1] + 1)])
    second = a.iterate()
    assert (second.window, second.iteration) == (0, 1) and a.last_span() == s0
    s1 = a.window_span()
    a.write_zone(0, [wave_sample(z, t, 0.01) for t in range(s1[0], s1[1] + 1)])
    third = a.advance()
    a.finalize()

    b = surfzone.Participant.connect(server.url, 60.0)
    open_box(b, coupled_box, end_tick=20)
    b.write_zone(0, [wave_sample(z, t, 0.01) for t in range(s0[0], s0[1] + 1)])
    b0 = b.advance()
    b.write_zone(0, [wave_sample(z, t, 0.01) for t in range(s1[0], s1[1] + 1)])
    b1 = b.advance()
    b.finalize()

    def bits(o):
        f = o.feedback[0]
        return (f.eta.tobytes(), f.u_surface.tobytes(), f.w_surface.tobytes(), sorted(o.gauges.items()), o.sph_steps)

    assert bits(first) != bits(second), "the iteration's samples changed the answer"
    assert bits(second) == bits(b0)
    assert bits(third) == bits(b1)

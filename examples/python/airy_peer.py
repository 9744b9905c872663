#!/usr/bin/env python3
"""A linear-wave model coupled to a surfzone SPH box: the smallest real peer in Python.

The model is Airy's regular wave (linear potential flow) on the server's depth, ramped in
over the first period, with Wheeler stretching above the still level and the return current
that carries the wave's mass flux back (so the box neither fills nor drains). Each coupling
window it fills the coupled zone's grid (eta at ``eta_xi``; u, w at every
(velocity_xi, section, z)) at every tick of the window, advances SPH, and keeps SPH's gauges.

Run it against a server (``surfzone serve`` or the container)::

    surfzone serve --data srv &
    python examples/python/airy_peer.py --scene examples/scenes/coupled_box.xml --periods 4

It prints a JSON summary: the wave height SPH's gauges saw over the last period beside the
model's own.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

import surfzone


def wavenumber(omega: float, depth: float, g: float) -> float:
    """k from the linear dispersion relation omega^2 = g k tanh(k d) (Newton's method)."""
    k = omega * omega / g
    for _ in range(50):
        t = math.tanh(k * depth)
        f = g * k * t - omega * omega
        df = g * t + g * k * depth * (1.0 - t * t)
        step = f / df
        k -= step
        if abs(step) < 1e-14 * k:
            break
    return k


class AiryWave:
    """Airy's wave of height H and period T on depth d, ramped in over ``ramp`` seconds."""

    def __init__(self, height: float, period: float, depth: float, g: float, ramp: float):
        self.a = height / 2.0
        self.omega = 2.0 * math.pi / period
        self.k = wavenumber(self.omega, depth, g)
        self.d = depth
        self.g = g
        self.ramp = ramp

    def amplitude(self, t: float) -> float:
        if t >= self.ramp:
            return self.a
        return self.a * 0.5 * (1.0 - math.cos(math.pi * t / self.ramp))

    def eta(self, x: np.ndarray, t: float) -> np.ndarray:
        return self.amplitude(t) * np.cos(self.k * x - self.omega * t)

    def velocity(self, x: float, z_rel: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """u, w at x and heights z_rel above the still level; the return current taken off u."""
        a, k, d, om = self.amplitude(t), self.k, self.d, self.omega
        eta = a * math.cos(k * x - om * t)
        # Wheeler stretching: the water column from bed to crest mapped onto bed to still level.
        zs = np.clip(d * (np.minimum(z_rel, eta) - eta) / (d + eta), -d, 0.0)
        ph = k * x - om * t
        u = a * om * np.cosh(k * (zs + d)) / math.sinh(k * d) * math.cos(ph)
        w = a * om * np.sinh(k * (zs + d)) / math.sinh(k * d) * math.sin(ph)
        back = self.g * a * a * k / (2.0 * om * d)
        return u - back, w


def sample(wave: AiryWave, zone: surfzone.ZoneLayout, swl: float, tick: int, t: float) -> surfzone.ZoneSample:
    """The zone's grid at time t: the zone faces along its normal from its origin."""
    ox, _, _ = zone.origin
    nx = zone.normal[0]
    eta = wave.eta(ox + nx * zone.eta_xi, t)
    n_xi, n_section, _ = zone.velocity_shape
    z_rel = zone.z - swl
    u = []
    w = []
    for xi in zone.velocity_xi:
        uu, ww = wave.velocity(ox + nx * xi, z_rel, t)
        for _ in range(n_section):
            u.append(nx * uu)
            w.append(ww)
    u_arr = np.concatenate(u)
    w_arr = np.concatenate(w) if zone.takes_w else None
    assert u_arr.size == n_xi * n_section * zone.z.size
    return surfzone.ZoneSample(tick=tick, eta=eta, u=u_arr, w=w_arr)


def run(args: argparse.Namespace) -> dict:
    with open(args.scene, encoding="utf-8") as f:
        scene_xml = f.read()
    if args.zenoh:
        p = surfzone.Participant.connect_zenoh(args.server, args.zenoh, args.timeout)
    else:
        p = surfzone.Participant.connect(args.server, args.timeout)
    opened = p.open_session(scene_xml, {}, "airy-peer", args.timeout)
    c = opened.constants
    tick = args.window / args.substeps
    end_tick = round(args.periods * args.period / tick)
    # SPH reports its surface back at 0.5 m and 1.0 m into the box (the zone's plane at 0).
    feedback_xi = [0.5, 1.0]
    p.handshake(constants=c, tick_seconds=tick, window_ticks=args.substeps, end_tick=end_tick,
                feedback={z.zone: feedback_xi for z in opened.zones}, participant="airy-peer")
    wave = AiryWave(args.height, args.period, c.depth, c.g, ramp=args.period)
    gauges: dict[str, list[tuple[float, float]]] = {}
    feedback = None
    while p.is_coupling_ongoing():
        t0, t1 = p.window_span()
        for z in p.zones():
            p.write_zone(z.zone, [sample(wave, z, c.swl, t, t * tick) for t in range(t0, t1 + 1)])
        out = p.advance()
        feedback = out.feedback
        for name, value in out.gauges.items():
            gauges.setdefault(name, []).append((out.end_tick * tick, value))
    state = p.finalize()
    t_end = end_tick * tick
    heights = {}
    for name, series in gauges.items():
        last = [v for t, v in series if t > t_end - args.period - 1e-9]
        heights[name] = max(last) - min(last)
    return {
        "scene": args.scene,
        "transport": "zenoh" if args.zenoh else "grpc",
        "windows": state.windows_done,
        "sph_steps": state.sph_steps,
        "height_m": args.height,
        "period_s": args.period,
        "depth_m": c.depth,
        "sph_height_last_period_m": heights,
        # SPH's feedback at the last window's end: eta (m from the still level) at feedback_xi.
        "sph_feedback_last": {
            str(zone): {"xi_m": list(f.xi), "eta_m": list(f.eta), "u_surface_m_s": list(f.u_surface)}
            for zone, f in (feedback or {}).items()
        },
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--server", default="http://127.0.0.1:50051", help="the server's gRPC address")
    ap.add_argument("--zenoh", default=None, help="the server's zenoh endpoint: windows over zenoh")
    ap.add_argument("--scene", required=True, help="a scene with a coupled inlet")
    ap.add_argument("--height", type=float, default=0.05, help="wave height (m)")
    ap.add_argument("--period", type=float, default=1.3, help="wave period (s)")
    ap.add_argument("--periods", type=float, default=4.0, help="simulated time in periods (the 1-period ramp included)")
    ap.add_argument("--window", type=float, default=0.05, help="coupling window (s)")
    ap.add_argument("--substeps", type=int, default=5, help="ticks per window")
    ap.add_argument("--timeout", type=float, default=120.0, help="each call's timeout (s)")
    args = ap.parse_args(argv)
    try:
        summary = run(args)
    except surfzone.Error as e:
        print(f"airy_peer: {e}", file=sys.stderr)
        return 1
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

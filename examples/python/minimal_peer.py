"""The minimal surfzone peer (docs/coupling-guide.md): a ramped Airy wave into a coupled box.

    python minimal_peer.py URL SCENE.xml PERIODS
"""
import math
import sys

import numpy as np
import surfzone

url, scene, periods = sys.argv[1], sys.argv[2], float(sys.argv[3])
H, T = 0.05, 1.3  # the wave: height (m), period (s)
p = surfzone.Participant.connect(url, 60.0)
with open(scene) as f:
    opened = p.open_session(f.read(), {}, "minimal-python", 60.0)
c = opened.constants  # the scene's g, rho0, depth, swl: the handshake must repeat them
tick = 0.01  # the peer's clock: 10 ms ticks, 5 a window
p.handshake(constants=c, tick_seconds=tick, window_ticks=5, end_tick=round(periods * T / tick))
om, d = 2 * math.pi / T, c.depth
k = om * om / c.g
for _ in range(50):  # the dispersion relation om^2 = g k tanh(k d), by Newton
    th = math.tanh(k * d)
    k -= (c.g * k * th - om * om) / (c.g * th + c.g * k * d * (1 - th * th))

m1 = []
while p.is_coupling_ongoing():
    t0, t1 = p.window_span()
    for z in p.zones():
        x0, nx = z.origin[0], z.normal[0]  # the zone's plane and its normal along x
        samples = []
        for tk in range(t0, t1 + 1):  # every tick of the window, both ends included
            t = tk * tick
            a = H / 2 * min(1.0, t / T)  # ramped in over one period
            eta = a * np.cos(k * (x0 + nx * z.eta_xi) - om * t)
            ph = k * (x0 + nx * z.velocity_xi[:, None, None]) - om * t  # (xi, section, z)
            zr = np.minimum(z.z[None, None, :] - c.swl, a * np.cos(ph))  # up to the surface
            f = a * om / math.sinh(k * d)
            back = c.g * a * a * k / (2 * om * d)  # the return current under the wave
            u = nx * (f * np.cosh(k * (zr + d)) * np.cos(ph) - back)
            w = f * np.sinh(k * (zr + d)) * np.sin(ph)
            shape = z.velocity_shape
            w = np.broadcast_to(w, shape) if z.takes_w else None  # w only where the zone takes it
            samples.append(surfzone.ZoneSample(tk, eta, np.broadcast_to(u, shape), w))
        p.write_zone(z.zone, samples)
    out = p.advance()  # SPH runs the window; its gauges and feedback come back
    m1.append((out.end_tick * tick, out.gauges["m1"]))
p.finalize()
last = [v for t, v in m1 if t > m1[-1][0] - T]
print(f"m1 height over the last period: {max(last) - min(last):.4f} m (the wave's: {H} m)")

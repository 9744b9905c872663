//! The minimal surfzone peer (docs/coupling-guide.md): a ramped Airy wave into a coupled box.
//!
//!     cargo run --release -p surfzone-client --example minimal_peer -- URL SCENE.xml PERIODS
use std::f64::consts::PI;
use std::time::Duration;
use surfzone_client::{Participant, proto};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let (url, scene, periods): (&str, &str, f64) = (&a[1], &a[2], a[3].parse()?);
    let (h, period) = (0.05, 1.3); // the wave: height (m), period (s)
    let mut p = Participant::connect(url, Duration::from_secs(60))?;
    let opened = p.open_session(
        &std::fs::read_to_string(scene)?,
        vec![],
        "minimal-rust",
        Duration::from_secs(60),
    )?;
    let c = opened.constants.unwrap_or_default(); // the scene's g, rho0, depth, swl
    let tick = 0.01; // the peer's clock: 10 ms ticks, 5 a window
    p.handshake(proto::HandshakeRequest {
        constants: Some(c),
        tick_seconds: tick,
        window_ticks: 5,
        end_tick: (periods * period / tick).round() as i64,
        ..Default::default()
    })?;
    let (om, d) = (2.0 * PI / period, c.depth);
    let mut k = om * om / c.g;
    for _ in 0..50 {
        let th = (k * d).tanh(); // the dispersion relation om^2 = g k tanh(k d), by Newton
        k -= (c.g * k * th - om * om) / (c.g * th + c.g * k * d * (1.0 - th * th));
    }
    let mut m1 = Vec::new();
    while p.is_coupling_ongoing() {
        let (t0, t1) = p.window_span();
        for z in p.zones().to_vec() {
            let (x0, nx) = (z.origin_x, z.normal_x); // the zone's plane and its normal along x
            let xis = if z.velocity_xi.is_empty() {
                vec![0.0]
            } else {
                z.velocity_xi.clone()
            };
            let mut samples = Vec::new();
            for tk in t0..=t1 {
                let t = tk as f64 * tick;
                let amp = h / 2.0 * (t / period).min(1.0); // ramped in over one period
                let eta = z
                    .eta_xi
                    .iter()
                    .map(|xi| amp * (k * (x0 + nx * xi) - om * t).cos())
                    .collect();
                let (mut u, mut w) = (Vec::new(), Vec::new());
                for xi in &xis {
                    let ph = k * (x0 + nx * xi) - om * t;
                    for _ in 0..z.section.len().max(1) {
                        for zz in &z.z {
                            let zr = (zz - c.swl).min(amp * ph.cos()); // up to the surface
                            let f = amp * om / (k * d).sinh();
                            let back = c.g * amp * amp * k / (2.0 * om * d); // the return current
                            u.push(nx * (f * (k * (zr + d)).cosh() * ph.cos() - back));
                            w.push(f * (k * (zr + d)).sinh() * ph.sin());
                        }
                    }
                }
                if !z.takes_w {
                    w.clear(); // w only where the zone takes it
                }
                samples.push(proto::ZoneSample { tick: tk, eta, u, w });
            }
            p.write_zone(z.zone, samples);
        }
        let out = p.advance()?; // SPH runs the window; its gauges and feedback come back
        let g = out.gauges.iter().find(|g| g.name == "m1").map_or(f64::NAN, |g| g.value);
        m1.push((out.end_tick as f64 * tick, g));
    }
    p.finalize()?;
    let end = m1.last().map_or(0.0, |m| m.0);
    let last: Vec<f64> = m1.iter().filter(|m| m.0 > end - period).map(|m| m.1).collect();
    let hi = last.iter().cloned().fold(f64::MIN, f64::max);
    let lo = last.iter().cloned().fold(f64::MAX, f64::min);
    println!("m1 height over the last period: {:.4} m (the wave's: {h} m)", hi - lo);
    Ok(())
}

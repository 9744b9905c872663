//! The 2nd-order bound long waves of a long-crested irregular sea, and the piston motion that
//! makes them instead of a spurious free long wave (docs/physics.md, "2nd order irregular").
//!
//! **The wave.** Two components n and m (ω_n > ω_m) of a linear sea, η_i = a_i cos ψ_i with
//! ψ_i = ω_i t + φ_i − k_i x, force a long wave at their difference frequency that travels with
//! the group: η_nm = D_nm a_n a_m cos(ψ_n − ψ_m). D_nm is Hasselmann's (1962) difference
//! interaction coefficient for unidirectional waves in finite depth (the form Sharma & Dean 1981
//! and Herbers et al. 1994 write); it is negative, the set-down under the groups, and tends to
//! Longuet-Higgins & Stewart's (1962) set-down −g(2c_g/c − 1/2)/(g d − c_g²) as ω_n → ω_m.
//!
//! **Its flux.** Exact continuity, ∂η/∂t + ∂Q/∂x = 0, gives the pair's whole 2nd-order volume
//! flux Q_nm = (Δω/Δk) η_nm. Part of it is the Stokes transport of the two components, η·u at
//! the still water level: ½ a_n a_m (ω_n coth k_n d + ω_m coth k_m d) cos(ψ_n − ψ_m); the rest is
//! the Eulerian flux of the bound long wave, which [`BoundPair::flux`] keeps (the long-wave
//! velocity is that flux over d, uniform over depth: the long-wave approximation, Δk d small).
//!
//! **The paddle** (Barthel et al. 1983; Sand 1982; the seed's Hughes 1993 piston form), by the
//! volume between the piston face and a section just beyond its evanescent near field: to
//! second order the flux through that section is d dX/dt + d(η(0) X)/dt, which must equal the
//! bound flux Q_nm with no free long wave. With X₁ = Σ A_i sin ψ_i (Biesel) and the elevation at
//! the face η(0) = Σ (a_i cos ψ_i + E_i sin ψ_i), E_i the first-order evanescent modes'
//! elevation there, the difference-frequency part of the paddle motion is
//!
//! X_nm = [D a_n a_m / (Δk d) + (a_n A_m − a_m A_n) / (2d)] sin Δψ − (A_n E_m + A_m E_n)/(2d) cos Δψ.
//!
//! The E terms are Schäffer's (1996) near-field terms in this long-wave form: they matter for
//! the high frequencies, which a piston fits badly.
//!
//! **Which pairs.** Those whose difference frequency lies in [fp/10, fmin): below the sea's band,
//! where the long wave is apart from the primary spectrum, and above a tenth of the peak
//! frequency. The displacement a long wave needs grows as 1/Δk, without bound as Δf → 0 (a
//! piston must push the whole wavelength's volume); a long wave of more than 10 peak periods is
//! many flume lengths long in SPH's few-wavelength flumes and barely completes a period in a
//! run, yet would take most of the stroke. For JONSWAP Hs 0.06 m, Tp 1.3 s in 0.27 m of water
//! (the bundled flume) the cut keeps 80 % of the bound waves' rms elevation (1.31 of 1.64 mm) and
//! cuts their stroke's rms from 41 mm (stretched bins) to 6 mm, beside 16 mm at first order.

use std::f64::consts::PI;

/// Hasselmann's difference-frequency coefficient D for components (ω_n, k_n) and (ω_m, k_m) in
/// depth d: the bound wave is D a_n a_m cos(ψ_n − ψ_m). Symmetric in n and m.
pub fn difference_coefficient(wn: f64, kn: f64, wm: f64, km: f64, d: f64, g: f64) -> f64 {
    let dw = wn - wm;
    let dk = (kn - km).abs();
    let c = dw * (wn * wn * wm * wm / (g * g) + kn * km)
        - 0.5 * (wn * km * km / (km * d).cosh().powi(2) - wm * kn * kn / (kn * d).cosh().powi(2));
    let resonance = g * dk * (dk * d).tanh() - dw * dw;
    -g * kn * km / (2.0 * wn * wm) + (wn * wn - wn * wm + wm * wm) / (2.0 * g) - c * g * dw / (wn * wm * resonance)
}

/// Evanescent modes summed for a piston's face: 400 modes leave a relative remainder near 1e-5
/// (terms fall as j⁻³).
const EVANESCENT_MODES: usize = 400;

/// The elevation of a piston's first-order evanescent modes at its face, per unit displacement
/// amplitude, in phase with the displacement: the piston X = A sin ωt raises Σ_j η_j = ε A sin ωt
/// there, ε = Σ_j 2 tan(κ_j d) sin(2κ_j d)/(sin 2κ_j d + 2κ_j d), κ_j the roots of
/// ω² = −g κ tan κd on ((j − ½)π/d, jπ/d) (Dean & Dalrymple's modal expansion of the
/// uniform paddle velocity).
pub fn piston_evanescent_elevation(omega: f64, d: f64, g: f64) -> f64 {
    let w2 = omega * omega;
    (1..=EVANESCENT_MODES)
        .map(|j| {
            let kappa = evanescent_root(w2, d, g, j);
            let (t, s2) = ((kappa * d).tan(), (2.0 * kappa * d).sin());
            2.0 * t * s2 / (s2 + 2.0 * kappa * d)
        })
        .sum()
}

/// The j-th root κ of ω² + g κ tan κd = 0, by bisection on ((j − ½)π/d, jπ/d), where the left
/// side rises from −∞ to ω² > 0: one sign change.
pub fn evanescent_root(w2: f64, d: f64, g: f64, j: usize) -> f64 {
    let f = |x: f64| w2 + g * x * (x * d).tan();
    let span = PI / d;
    let (mut lo, mut hi) = ((j as f64 - 0.5) * span, j as f64 * span);
    // f → −∞ just right of (j − ½)π/d and f = ω² > 0 at jπ/d.
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// One difference-frequency pair's bound long wave: η = amplitude · cos(ψ_hi − ψ_lo).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct BoundPair {
    /// The higher and lower component's index in the sea.
    pub hi: usize,
    pub lo: usize,
    /// Δω = ω_hi − ω_lo and Δk = k_hi − k_lo.
    pub omega: f64,
    pub k: f64,
    /// D a_hi a_lo (m; negative: a set-down).
    pub amplitude: f64,
    /// Amplitude of the bound wave's Eulerian volume flux per unit width (m²/s), in phase with
    /// its elevation: (Δω/Δk) D a a − the components' Stokes transport.
    pub flux: f64,
}

/// The pairs of `components` ((ω, k, a) each, in increasing frequency) whose difference
/// frequency lies in [f_low, f_high), in depth d.
pub fn pairs(components: &[(f64, f64, f64)], f_low: f64, f_high: f64, d: f64, g: f64) -> Vec<BoundPair> {
    let mut out = Vec::new();
    for (hi, &(wn, kn, an)) in components.iter().enumerate() {
        for (lo, &(wm, km, am)) in components.iter().enumerate().take(hi) {
            let dw = wn - wm;
            if !(dw > 0.0 && dw >= 2.0 * PI * f_low && dw < 2.0 * PI * f_high) {
                continue;
            }
            let amplitude = difference_coefficient(wn, kn, wm, km, d, g) * an * am;
            let stokes = 0.5 * an * am * (wn / (kn * d).tanh() + wm / (km * d).tanh());
            out.push(BoundPair {
                hi,
                lo,
                omega: dw,
                k: kn - km,
                amplitude,
                flux: dw / (kn - km) * amplitude - stokes,
            });
        }
    }
    out
}

/// The piston's motion for one pair, as (amplitude, phase offset) of B sin(Δψ + offset), given
/// the pair's components' elevation amplitudes a, Biesel displacement amplitudes A and
/// evanescent elevations E at the face (see the module's formula).
pub fn piston_pair_motion(p: &BoundPair, a: (f64, f64), disp: (f64, f64), ev: (f64, f64), d: f64) -> (f64, f64) {
    let (an, am) = a;
    let (xn, xm) = disp;
    let (en, em) = ev;
    let s = p.amplitude / (p.k * d) + (an * xm - am * xn) / (2.0 * d);
    let c = -(xn * em + xm * en) / (2.0 * d);
    (s.hypot(c), c.atan2(s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::waves::wavenumber;
    use std::f64::consts::TAU;

    const G: f64 = 9.81;

    fn k_of(omega: f64, d: f64) -> f64 {
        wavenumber(TAU / omega, d, G)
    }

    /// Sharma & Dean's (1981) form of the same coefficient, written independently (in R = ω²/g):
    /// a second published route to D; the two must agree to round-off.
    fn sharma_dean(w1: f64, w2: f64, d: f64) -> f64 {
        let (k1, k2) = (k_of(w1, d), k_of(w2, d));
        let (r1, r2) = (w1 * w1 / G, w2 * w2 / G);
        let (s1, s2) = (r1.sqrt(), r2.sqrt());
        let km = (k1 - k2).abs();
        let dm = ((s1 - s2) * (s2 * (k1 * k1 - r1 * r1) - s1 * (k2 * k2 - r2 * r2))
            + 2.0 * (s1 - s2).powi(2) * (k1 * k2 + r1 * r2))
            / ((s1 - s2).powi(2) - km * (km * d).tanh());
        0.5 * ((dm - (k1 * k2 + r1 * r2)) / (s1 * s2) + (r1 + r2))
    }

    /// D agrees with Sharma & Dean's form, is symmetric, and tends to Longuet-Higgins &
    /// Stewart's set-down under a group as the two frequencies close (first order in Δω: at
    /// Δω = 1e-4 ω the two agree within 1e-3).
    #[test]
    fn coefficient_matches_two_theories() {
        let d = 0.5;
        for w in [2.0, 4.0, 6.0, 9.0] {
            for dw in [1e-4 * w, 0.3, 1.0] {
                let (wn, wm) = (w + dw, w);
                let (kn, km) = (k_of(wn, d), k_of(wm, d));
                let dn = difference_coefficient(wn, kn, wm, km, d, G);
                let sd = sharma_dean(wn, wm, d);
                assert!((dn / sd - 1.0).abs() < 1e-9, "ω {w} Δω {dw}: {dn} vs Sharma–Dean {sd}");
                let swapped = difference_coefficient(wm, km, wn, kn, d, G);
                assert!((swapped / dn - 1.0).abs() < 1e-12);
                assert!(dn < 0.0, "a set-down");
            }
            let k = k_of(w, d);
            let c = w / k;
            let cg = 0.5 * c * (1.0 + 2.0 * k * d / (2.0 * k * d).sinh());
            let lhs = -G * (2.0 * cg / c - 0.5) / (G * d - cg * cg);
            let wn = w * (1.0 + 1e-4);
            let dn = difference_coefficient(wn, k_of(wn, d), w, k, d, G);
            assert!((dn / lhs - 1.0).abs() < 1e-3, "ω {w}: {dn} vs set-down {lhs}");
        }
    }

    /// The evanescent modes' elevation is the volume they store: d/dt ∫₀^∞ η_ev dx must equal
    /// the flux the piston pushes beyond the progressive wave's, so Σ_j E_j/κ_j = d·A − a/k
    /// (A the displacement amplitude, a = A·H/S the progressive amplitude) — an identity the
    /// mode sum must meet. And ε → 0 in shallow water, where the piston fits the long wave.
    #[test]
    fn evanescent_modes_store_the_flux_mismatch() {
        let d = 0.5;
        for w in [2.0, 5.0, 9.0] {
            let k = k_of(w, d);
            let kd = k * d;
            let m1 = 2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd);
            let stored: f64 = (1..=EVANESCENT_MODES)
                .map(|j| {
                    let kappa = evanescent_root(w * w, d, G, j);
                    let (t, s2) = ((kappa * d).tan(), (2.0 * kappa * d).sin());
                    2.0 * t * s2 / (s2 + 2.0 * kappa * d) / kappa
                })
                .sum();
            let expected = d - m1 / k;
            assert!((stored / expected - 1.0).abs() < 1e-6, "ω {w}: {stored} vs {expected}");
            assert!(piston_evanescent_elevation(w, d, G) > 0.0);
        }
        let shallow = piston_evanescent_elevation(0.2, 0.5, G);
        assert!(shallow < 1e-3, "shallow water: ε = {shallow}");
    }

    /// The paddle formula closes the second-order volume balance: in the time domain, for a
    /// three-component sea, d·dX₂/dt + [d(η(0)X₁)/dt] at the difference frequencies equals the
    /// bound waves' whole flux Σ (Δω/Δk) η_nm at the face, to the finite-difference error.
    #[test]
    fn paddle_motion_closes_the_volume_balance() {
        let d = 0.4;
        let comps: Vec<(f64, f64, f64, f64)> = [(4.0, 0.02, 0.3), (4.6, 0.03, 1.9), (5.1, 0.015, 4.0)]
            .iter()
            .map(|&(w, a, phi)| (w, k_of(w, d), a, phi))
            .collect();
        let table: Vec<(f64, f64, f64)> = comps.iter().map(|&(w, k, a, _)| (w, k, a)).collect();
        let pairs = pairs(&table, 0.0, 10.0, d, G);
        assert_eq!(pairs.len(), 3);
        let disp: Vec<f64> = comps
            .iter()
            .map(|&(w, k, a, _)| {
                let kd = k * d;
                let _ = w;
                a / (2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd))
            })
            .collect();
        let ev: Vec<f64> = comps
            .iter()
            .zip(&disp)
            .map(|(c, x)| x * piston_evanescent_elevation(c.0, d, G))
            .collect();
        let motion: Vec<(f64, f64)> = pairs
            .iter()
            .map(|p| {
                piston_pair_motion(
                    p,
                    (comps[p.hi].2, comps[p.lo].2),
                    (disp[p.hi], disp[p.lo]),
                    (ev[p.hi], ev[p.lo]),
                    d,
                )
            })
            .collect();
        let dpsi = |p: &BoundPair, t: f64| p.omega * t + comps[p.hi].3 - comps[p.lo].3;
        let x2 = |t: f64| -> f64 {
            pairs
                .iter()
                .zip(&motion)
                .map(|(p, &(b, off))| b * (dpsi(p, t) + off).sin())
                .sum()
        };
        // The difference-frequency part of η(0)·X₁ from the two series themselves, over every
        // ordered pair i ≠ j: η(0) = Σ (a cos ψ + E sin ψ), X₁ = Σ A sin ψ.
        let psi = |i: usize, t: f64| comps[i].0 * t + comps[i].3;
        let eta_x1 = |t: f64| -> f64 {
            let mut sum = 0.0;
            for i in 0..3 {
                for j in (0..3).filter(|&j| j != i) {
                    let (a, e, x) = (comps[i].2, ev[i], disp[j]);
                    let delta = psi(i, t) - psi(j, t);
                    // cos ψ_i sin ψ_j → ½ sin(ψ_j − ψ_i); sin ψ_i sin ψ_j → ½ cos(ψ_i − ψ_j).
                    sum += 0.5 * a * x * (-delta).sin() + 0.5 * e * x * delta.cos();
                }
            }
            sum
        };
        let flux = |t: f64| -> f64 {
            pairs
                .iter()
                .map(|p| p.omega / p.k * p.amplitude * dpsi(p, t).cos())
                .sum()
        };
        let h = 1e-5;
        let scale: f64 = pairs.iter().map(|p| (p.omega / p.k * p.amplitude).abs()).sum();
        for i in 0..50 {
            let t = 0.37 * i as f64;
            let lhs = d * (x2(t + h) - x2(t - h)) / (2.0 * h) + (eta_x1(t + h) - eta_x1(t - h)) / (2.0 * h);
            assert!((lhs - flux(t)).abs() < 1e-6 * scale, "t {t}: {lhs} vs {}", flux(t));
        }
    }
}

//! Gauge CSVs byte for byte as DualSPHysics v5 writes them: `Gauges<Type>_<name>.csv`, one
//! header line, `;` separators, LF endings, time as C's `%f` and every other value as `%g`.

use super::append_csv::AppendCsv;
use std::path::Path;
use surfzone_engine::gauges::{GaugeDef, GaugeKind, GaugeValue};

/// C's `printf("%g", x)` (precision 6) for the f32 values DualSPHysics stores.
pub fn fmt_g(x: f32) -> String {
    let v = x as f64;
    if v == 0.0 {
        return if v.is_sign_negative() { "-0".into() } else { "0".into() };
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    // The exponent after rounding to 6 significant digits decides the style.
    let e_form = format!("{v:.5e}");
    let (mant, exp) = e_form.split_once('e').unwrap_or((&e_form, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-4..6).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        strip_zeros(&format!("{v:.decimals$}"))
    } else {
        let m = strip_zeros(mant);
        format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    }
}

fn strip_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// C's `%f` for doubles.
pub fn fmt_f(x: f64) -> String {
    format!("{x:.6}")
}

pub fn header(kind: &GaugeKind) -> &'static str {
    match kind {
        GaugeKind::Velocity { .. } => "time [s];velx [m/s];vely [m/s];velz [m/s];posx [m];posy [m];posz [m]",
        GaugeKind::Swl { .. } => {
            "time [s];swlx [m];swly [m];swlz [m];pos0x [m];pos0y [m];pos0z [m];pos2x [m];pos2y [m];pos2z [m]"
        }
        GaugeKind::MaxZ { .. } => "time [s];zmax [m];posx [m];posy [m];posz [m]",
        GaugeKind::Force { .. } => "time [s];force [N];forcex [N];forcey [N];forcez [N]",
    }
}

fn g3(v: glam::DVec3) -> String {
    let f = v.as_vec3();
    format!("{};{};{}", fmt_g(f.x), fmt_g(f.y), fmt_g(f.z))
}

/// One data row for a measurement of `def` at `time`.
pub fn row(def: &GaugeDef, time: f64, value: &GaugeValue) -> String {
    let t = fmt_f(time);
    match (&def.kind, value) {
        (GaugeKind::Velocity { point }, GaugeValue::Velocity(v)) => format!("{t};{};{}", g3(*v), g3(*point)),
        (GaugeKind::Swl { point0, point2, .. }, GaugeValue::Swl(p)) => {
            format!("{t};{};{};{}", g3(*p), g3(*point0), g3(*point2))
        }
        (GaugeKind::MaxZ { point0, .. }, GaugeValue::MaxZ(z)) => format!("{t};{};{}", fmt_g(*z as f32), g3(*point0)),
        (GaugeKind::Force { .. }, GaugeValue::Force(f)) => format!("{t};{};{}", fmt_g(f.as_vec3().length()), g3(*f)),
        _ => unreachable!("gauge kind and value always match: both come from the same GaugeDef"),
    }
}

/// The CSV of one gauge, `Gauges<Type>_<name>.csv` in `dir`, created with its header at the
/// first flush.
pub fn gauge_file(dir: &Path, def: &GaugeDef) -> AppendCsv {
    AppendCsv::new(
        dir.join(format!("Gauges{}_{}.csv", def.kind.tag(), def.name)),
        header(&def.kind),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values checked against C's printf("%g") on this machine.
    #[test]
    fn percent_g_matches_c() {
        for (x, s) in [
            (0.0f32, "0"),
            (1.0, "1"),
            (0.5, "0.5"),
            (-9.81, "-9.81"),
            (1e-5, "1e-05"),
            (0.0001, "0.0001"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (0.2, "0.2"),
            (2.05, "2.05"),
            (2.7182817, "2.71828"),
            (-0.000123456, "-0.000123456"),
        ] {
            assert_eq!(fmt_g(x), s, "{x}");
        }
        assert_eq!(fmt_f(0.01), "0.010000");
    }
}

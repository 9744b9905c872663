//! The reference data the validations compare with, each set with its source.

/// Koshizuka & Oka (1996) surge front, as digitised in pypr/pysph (`shared/reference`):
/// (T = t·sqrt(2g/a), Z = x_front/a).
pub const KOSHIZUKA_OKA_1996: &[(f64, f64)] = &[
    (0.0, 1.000),
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312–324, doi:10.1098/rsta.1952.0007: the
/// surge front of the same column (n² = 2) in their two sizes, a = 2.25 in and a = 1.125 in
/// (their Fig. 3 as digitised in pypr/pysph, `pysph/examples/db_exp_data.py`): (T, Z) as for
/// [`KOSHIZUKA_OKA_1996`]. The second experiment on this geometry shows how far the measured
/// fronts themselves differ: at T = 2.72 they give Z = 3.24 and 3.37 where Koshizuka & Oka's
/// gives 3.00.
pub const MARTIN_MOYCE_1952_A225: &[(f64, f64)] = &[
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
    (4.034, 4.944),
];

/// See [`MARTIN_MOYCE_1952_A225`]; the smaller column, a = 1.125 in.
pub const MARTIN_MOYCE_1952_A1125: &[(f64, f64)] = &[
    (0.849, 1.245),
    (1.212, 1.443),
    (1.602, 1.884),
    (2.283, 2.689),
    (2.950, 3.728),
    (3.598, 4.528),
];

/// Linear interpolation in a table of (T, Z), `None` outside its range.
pub fn interpolate_within(s: &[(f64, f64)], t: f64) -> Option<f64> {
    let (first, last) = (s.first()?.0, s.last()?.0);
    (first..=last).contains(&t).then(|| interpolate(s, t))
}

/// Linear interpolation in a time series (clamped at the ends).
pub fn interpolate(s: &[(f64, f64)], t: f64) -> f64 {
    match s.iter().position(|(ti, _)| *ti >= t) {
        None => s.last().map(|p| p.1).unwrap_or(f64::NAN),
        Some(0) => s[0].1,
        Some(i) => {
            let (t0, x0) = s[i - 1];
            let (t1, x1) = s[i];
            x0 + (x1 - x0) * (t - t0) / (t1 - t0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_tables_interpolate_only_within_their_range() {
        let mm = MARTIN_MOYCE_1952_A225;
        assert_eq!(interpolate_within(mm, 2.547), Some(2.995));
        let z = interpolate_within(mm, 2.719).unwrap();
        assert!((z - (2.995 + (4.134 - 2.995) * (2.719 - 2.547) / (3.345 - 2.547))).abs() < 1e-12);
        assert_eq!(interpolate_within(mm, 0.381), None);
        assert_eq!(interpolate_within(mm, 5.0), None);
        assert_eq!(interpolate_within(&[], 1.0), None);
    }
}

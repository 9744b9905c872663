//! Gauge records as the figures read them: resampled on a uniform time base, and their wave
//! heights by zero up-crossing.

/// The mean crest-to-trough height, by zero up-crossing about its mean level, of each gauge's
/// record inside the window (NaN for a record with no whole wave there).
pub fn zero_crossing_heights(records: &[Vec<(f64, f64)>], window: (f64, f64)) -> Vec<f64> {
    records
        .iter()
        .map(|r| {
            let inside: Vec<(f64, f64)> = r.iter().copied().filter(|(t, _)| *t >= window.0).collect();
            let mean = inside.iter().map(|s| s.1).sum::<f64>() / inside.len() as f64;
            let waves = surfzone_engine::waves::zero_up_crossing_waves(&inside, mean);
            waves.iter().map(|w| w.height).sum::<f64>() / waves.len() as f64
        })
        .collect()
}

/// Records resampled on a uniform time base of `n` samples over the window.
pub fn resample(records: &[Vec<(f64, f64)>], window: (f64, f64), n: usize) -> Vec<Vec<f64>> {
    let dt = (window.1 - window.0) / n as f64;
    records
        .iter()
        .map(|r| {
            (0..n)
                .map(|i| {
                    let t = window.0 + i as f64 * dt;
                    let j = r.partition_point(|(tt, _)| *tt < t).clamp(1, r.len() - 1);
                    let ((t0, z0), (t1, z1)) = (r[j - 1], r[j]);
                    z0 + (z1 - z0) * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
                })
                .collect()
        })
        .collect()
}

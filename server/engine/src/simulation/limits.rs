//! The limits on excluded fluid (`PartsOutMax`, `MinFluidStop`) every backend checks after its
//! steps.

use crate::error::NumericalError;
use crate::scene::params::Parameters;

/// Stops a run whose excluded fluid (`out` of `initial`) passes PartsOutMax or leaves less than
/// MinFluidStop: the rule every backend applies after its steps.
pub fn check_exclusion_limits(
    p: &Parameters,
    out: usize,
    initial: usize,
    time: f64,
    step: u64,
) -> Result<(), NumericalError> {
    let n0 = initial;
    if p.parts_out_max < 1.0 && out as f64 > p.parts_out_max * n0 as f64 {
        return Err(NumericalError::TooManyExcluded {
            excluded: out,
            initial: n0,
            limit: p.parts_out_max,
            rule: "PartsOutMax",
            time,
            step,
        });
    }
    // With open boundary zones more fluid than the run began with can have left.
    if p.min_fluid_stop > 0.0 && (n0.saturating_sub(out) as f64) < p.min_fluid_stop * n0 as f64 {
        return Err(NumericalError::TooManyExcluded {
            excluded: out,
            initial: n0,
            limit: 1.0 - p.min_fluid_stop,
            rule: "MinFluidStop",
            time,
            step,
        });
    }
    Ok(())
}

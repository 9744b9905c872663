//! The variable time step (Monaghan & Kos 1999, DualSPHysics's form):
//! dt = CFL · min( sqrt(h/|a|max), h / (max(c0, 10|v|max) + h · ViscDt_max) ),
//! raised to dt_min = CoefDtMin · h / c0 when it falls below (each such step is counted).

/// The inputs and limits of the time-step rule.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct TimeStepRule {
    pub h: f64,
    pub c0: f64,
    pub cfl: f64,
    pub dt_min: f64,
    pub dt_fixed: Option<f64>,
}

impl TimeStepRule {
    /// The largest time step the rule can give: CFL · h / c0 (the viscous term and |v| only
    /// shorten it), or dt_min where that is larger, or DtFixed.
    pub fn max_dt(&self) -> f64 {
        self.dt_fixed.unwrap_or((self.cfl * self.h / self.c0).max(self.dt_min))
    }

    /// The time step after a force evaluation, and whether it was raised to dt_min.
    pub fn dt(&self, ace_max: f64, vel_max: f64, visc_dt_max: f64) -> (f64, bool) {
        if let Some(dt) = self.dt_fixed {
            return (dt, false);
        }
        let dt_force = if ace_max > 0.0 {
            (self.h / ace_max).sqrt()
        } else {
            f64::INFINITY
        };
        let dt_cv = self.h / (self.c0.max(10.0 * vel_max) + self.h * visc_dt_max);
        let dt = self.cfl * dt_force.min(dt_cv);
        if dt < self.dt_min {
            (self.dt_min, true)
        } else {
            (dt, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn still_water_step_is_acoustic() {
        let r = TimeStepRule {
            h: 0.01,
            c0: 40.0,
            cfl: 0.2,
            dt_min: 1e-6,
            dt_fixed: None,
        };
        let (dt, raised) = r.dt(9.81, 0.0, 0.0);
        assert!((dt - 0.2 * 0.01 / 40.0).abs() < 1e-15 && !raised);
        let (dt, raised) = r.dt(1e9, 0.0, 0.0);
        assert!(raised && dt == 1e-6);
    }
}

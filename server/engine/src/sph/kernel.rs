//! Smoothing kernels. Each gives W(r) and the factor F(r) with ∇_a W_ab = F(r) · r_ab, so the
//! interaction loops never divide by r.

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelKind {
    CubicSpline,
    Wendland,
}

/// A smoothing kernel of support 2h.
pub trait Kernel: Copy + Send + Sync {
    /// W(r) for r² = `r2`.
    fn w(&self, r2: f32) -> f32;
    /// F(r) = (dW/dr) / r, so that ∇_a W_ab = F · (x_a − x_b).
    fn fac(&self, r2: f32) -> f32;
}

/// Wendland C2 (Wendland 1995), as DualSPHysics uses it:
/// W = a_D (1 − q/2)⁴ (2q + 1), q = r/h < 2; a_D = 7/(4πh²) in 2D, 21/(16πh³) in 3D;
/// F = −5 a_D / h² · (1 − q/2)³.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wendland {
    inv_h: f32,
    ad: f32,
    bwen: f32,
}

impl Wendland {
    pub fn new(h: f64, three_d: bool) -> Self {
        let ad = if three_d {
            21.0 / (16.0 * std::f64::consts::PI * h * h * h)
        } else {
            7.0 / (4.0 * std::f64::consts::PI * h * h)
        };
        Wendland {
            inv_h: (1.0 / h) as f32,
            ad: ad as f32,
            bwen: (-5.0 * ad / (h * h)) as f32,
        }
    }
}

impl Wendland {
    /// (1/h, a_D, −5 a_D/h²), the f32 coefficients a device kernel needs.
    pub fn coefficients(&self) -> [f32; 3] {
        [self.inv_h, self.ad, self.bwen]
    }
}

impl Kernel for Wendland {
    #[inline(always)]
    fn w(&self, r2: f32) -> f32 {
        let q = r2.sqrt() * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let wq = 1.0 - 0.5 * q;
        let wq2 = wq * wq;
        self.ad * wq2 * wq2 * (2.0 * q + 1.0)
    }

    #[inline(always)]
    fn fac(&self, r2: f32) -> f32 {
        let q = r2.sqrt() * self.inv_h;
        let wq = (1.0 - 0.5 * q).max(0.0);
        self.bwen * wq * wq * wq
    }
}

/// Cubic spline (Monaghan & Lattanzio 1985): a_D = 10/(7πh²) in 2D, 1/(πh³) in 3D;
/// W = a_D (1 − 1.5q² + 0.75q³) for q < 1, a_D · 0.25 (2 − q)³ for 1 ≤ q < 2.
/// (DualSPHysics adds Monaghan's (2000) tensile correction to this kernel; surfzone does not.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline {
    inv_h: f32,
    ad: f32,
}

impl CubicSpline {
    pub fn new(h: f64, three_d: bool) -> Self {
        let ad = if three_d {
            1.0 / (std::f64::consts::PI * h * h * h)
        } else {
            10.0 / (7.0 * std::f64::consts::PI * h * h)
        };
        CubicSpline {
            inv_h: (1.0 / h) as f32,
            ad: ad as f32,
        }
    }
}

impl CubicSpline {
    /// (1/h, a_D), the f32 coefficients a device kernel needs.
    pub fn coefficients(&self) -> [f32; 2] {
        [self.inv_h, self.ad]
    }
}

impl Kernel for CubicSpline {
    #[inline(always)]
    fn w(&self, r2: f32) -> f32 {
        let q = r2.sqrt() * self.inv_h;
        if q < 1.0 {
            self.ad * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.ad * 0.25 * t * t * t
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn fac(&self, r2: f32) -> f32 {
        let r = r2.sqrt();
        let q = r * self.inv_h;
        // dW/dr = a_D/h · (−3q + 2.25q²) for q < 1, −0.75 a_D/h · (2 − q)² for q < 2.
        let dwdr = if q < 1.0 {
            self.ad * self.inv_h * (-3.0 * q + 2.25 * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -0.75 * self.ad * self.inv_h * t * t
        } else {
            0.0
        };
        if r > 0.0 { dwdr / r } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lattice sums on a full square/cubic lattice of spacing dp around the origin.
    fn lattice_sums<K: Kernel>(k: K, dp: f64, h: f64, three_d: bool) -> (f64, f64) {
        let n = (2.0 * h / dp).ceil() as i32 + 1;
        let vol = if three_d { dp * dp * dp } else { dp * dp };
        let (mut s0, mut s1) = (0.0, 0.0);
        let ys: Vec<i32> = if three_d { (-n..=n).collect() } else { vec![0] };
        for i in -n..=n {
            for &j in &ys {
                for l in -n..=n {
                    let r = [i as f64 * dp, j as f64 * dp, l as f64 * dp];
                    let r2 = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) as f32;
                    s0 += vol * k.w(r2) as f64;
                    // Σ V_b (x_b − x_a) ∂W_ab/∂x_a with x_a = 0: (−r_x)(F · (−r_x)) = F r_x².
                    s1 += vol * k.fac(r2) as f64 * (-(r[0] * r[0]));
                }
            }
        }
        (s0, s1)
    }

    /// VALIDATION.md's lattice sums for Wendland C2 in 2D: |1 − ΣVW| = 6.3e-3, 3.1e-3, 1.0e-3 and
    /// first moment 0.992, 0.994, 0.999 at coefh 1.0, 1.2, 1.5 (h = coefh·√2·dp). Checked to the
    /// quoted digits: ±0.2e-3 on the partition of unity, ±1e-3 on the moment. (The sum comes
    /// out above 1 on the lattice: ΣVW = 1.0063 at coefh 1.0.)
    #[test]
    fn wendland_2d_lattice_sums_match_validation_table() {
        let dp = 0.01;
        for (coefh, def, moment) in [(1.0, 6.3e-3, 0.992), (1.2, 3.1e-3, 0.994), (1.5, 1.0e-3, 0.999)] {
            let h = coefh * 2f64.sqrt() * dp;
            let (s0, s1) = lattice_sums(Wendland::new(h, false), dp, h, false);
            assert!(
                ((s0 - 1.0).abs() - def).abs() < 0.2e-3,
                "coefh {coefh}: 1-ΣVW = {}",
                1.0 - s0
            );
            assert!((s1 - moment).abs() < 1e-3, "coefh {coefh}: moment {s1}");
        }
    }

    /// In 3D the same sums approach 1; with h = coefh·√3·dp the kernel spans many more
    /// neighbours, so the partition of unity must hold to 1 % and the first moment to 1 %.
    #[test]
    fn wendland_and_cubic_3d_lattice_sums_are_near_one() {
        let dp = 0.01;
        let h = 1.0 * 3f64.sqrt() * dp;
        let (s0, s1) = lattice_sums(Wendland::new(h, true), dp, h, true);
        assert!((s0 - 1.0).abs() < 1e-2, "ΣVW = {s0}");
        assert!((s1 - 1.0).abs() < 1e-2, "moment = {s1}");
        let (c0, c1) = lattice_sums(CubicSpline::new(h, true), dp, h, true);
        assert!((c0 - 1.0).abs() < 1e-2, "cubic ΣVW = {c0}");
        assert!((c1 - 1.0).abs() < 1e-2, "cubic moment = {c1}");
    }

    /// The gradient factor is the derivative of W: compare with a central difference.
    #[test]
    fn gradient_factor_is_derivative_of_w() {
        let h = 0.02;
        for three_d in [false, true] {
            let wk = Wendland::new(h, three_d);
            let ck = CubicSpline::new(h, three_d);
            for i in 1..40 {
                let r = i as f64 * 0.001;
                let e = 1e-6;
                let dw = |f: &dyn Fn(f32) -> f32| {
                    (f(((r + e) * (r + e)) as f32) as f64 - f(((r - e) * (r - e)) as f32) as f64) / (2.0 * e)
                };
                let ww = dw(&|r2| wk.w(r2));
                let wc = dw(&|r2| ck.w(r2));
                let fw = wk.fac((r * r) as f32) as f64 * r;
                let fc = ck.fac((r * r) as f32) as f64 * r;
                let scale = wk.fac(1e-12) as f64 * h;
                assert!((ww - fw).abs() < 2e-3 * scale.abs(), "wendland r={r}: {ww} vs {fw}");
                assert!((wc - fc).abs() < 2e-3 * scale.abs(), "cubic r={r}: {wc} vs {fc}");
            }
        }
    }
}

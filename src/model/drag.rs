//! Drag (paper §2(b), ESM §2 eq. S.11; MODEL.md C13).
//!
//! `F_D = ½ρU²S C_D`, `C_D = C_f (1 + 1.5 D_L^{1.5} + 7 D_L³)`, with the flat-plate friction
//! coefficient `C_f = 1.33 Re^{−1/2}` (laminar, `Re < Re_cr`) or `0.072 Re^{−1/5}` (turbulent,
//! `Re ≥ Re_cr`; the paper leaves `Re = Re_cr` itself open, C13) and `D_L` the largest lateral
//! dimension over L.

/// Friction coefficient `C_f(Re)` (S.11).
pub fn friction_coefficient(re: f64, re_cr: f64) -> f64 {
    if re < re_cr {
        1.33 / re.sqrt()
    } else {
        0.072 * re.powf(-0.2)
    }
}

/// Drag coefficient `C_D = C_f (1 + 1.5 D_L^{1.5} + 7 D_L³)` (S.11).
pub fn drag_coefficient(cf: f64, dl_max: f64) -> f64 {
    cf * (1.0 + 1.5 * dl_max.powf(1.5) + 7.0 * dl_max.powi(3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_law_jumps_at_the_critical_reynolds_number() {
        let lam = friction_coefficient(4.999_999e5, 5e5);
        let turb = friction_coefficient(5e5, 5e5);
        assert!((lam - 1.33 / 5e5f64.sqrt()).abs() < 1e-9);
        assert!((turb - 0.072 * 5e5f64.powf(-0.2)).abs() < 1e-15);
        assert!(turb > lam, "the turbulent branch is higher at Re_cr");
        assert!((drag_coefficient(1.0, 0.0) - 1.0).abs() < 1e-15);
        assert!(
            (drag_coefficient(2.0, 0.1) - 2.0 * (1.0 + 1.5 * 0.1f64.powf(1.5) + 0.007)).abs()
                < 1e-15
        );
    }
}

//! Model constants (paper Appendix A(a), ESM S.5, S.11, S.12, eq. 8; MODEL.md preamble).
//!
//! One typed struct with the paper's values as defaults. The serde names are the paper's
//! symbols; they are the keys of `pipeline.yaml`'s `model:` section and of the `"params"`
//! object of `swimopt eval` input lines.

use serde::{Deserialize, Serialize};

/// Which real root of the steady-swimming equation is taken (C14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RootChoice {
    /// The smallest admissible root (slip U/c < 1, upward crossing): the paper's reading (C14).
    #[default]
    SmallestAdmissible,
    /// The largest admissible root (an option for sensitivity checks).
    LargestAdmissible,
    /// The smallest upward crossing, without requiring U/c < 1.
    SmallestUpward,
}

/// Integration constants of the boundary-condition correction (C12, item 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CorrectionConstants {
    /// The correction and its slope vanish at mid-body, s = 1/2 (default).
    #[default]
    Mid,
    /// The correction and its slope vanish at the nose, s = 0.
    Nose,
}

/// Units of the tail-amplitude variable `hT` (C2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum TailAmplitudeUnits {
    /// `hT` is ĥ_T/L (default).
    #[default]
    #[serde(rename = "L")]
    BodyLengths,
    /// `hT` is ĥ_T in metres.
    #[serde(rename = "m")]
    Metres,
}

/// Physical and numerical constants of one evaluation. Defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConstants {
    /// Density of water and body, ρ [kg/m³] (Appendix A(a); C5: one density for both).
    pub rho: f64,
    /// Kinematic viscosity of water, ν [m²/s] (Appendix A(a)).
    pub nu: f64,
    /// Isometric stress of red fibres, F0 [N/m²] (Appendix A(a)).
    #[serde(rename = "F0")]
    pub f0: f64,
    /// Maximum contraction velocity, v_max [fibre lengths/s] (Appendix A(a)).
    pub v_max: f64,
    /// Aggregate Young's modulus, E [N/m²] (Appendix A(a)).
    #[serde(rename = "E")]
    pub young_modulus: f64,
    /// Visco-elastic coefficient, ν_b [Pa s] (Appendix A(a); units per C9).
    pub nu_b: f64,
    /// Muscle fraction of the cross-section, μ0 = 2 A_m / A [-] (Appendix A(a)).
    pub mu0: f64,
    /// Hill curvature constant, G [-] (S.12).
    #[serde(rename = "G")]
    pub hill_g: f64,
    /// Prefactor of the standard metabolic rate P_s = Ps_coeff · m^Ps_exponent \[W\] (Appendix A(a)).
    #[serde(rename = "Ps_coeff")]
    pub ps_coeff: f64,
    /// Exponent of the standard metabolic rate (Appendix A(a)).
    #[serde(rename = "Ps_exponent")]
    pub ps_exponent: f64,
    /// Gravity used to make COT dimensionless, g [m/s²] (eq. 8).
    pub g: f64,
    /// Decay rate α of the corrective function δ(x) [-] (S.5).
    pub alpha: f64,
    /// Body wavelength λ_b/L [-] (§3: fixed to 1).
    #[serde(rename = "lambda_b_over_L")]
    pub lambda_b_over_l: f64,
    /// Order N of the Fourier–Chebyshev expansion of the motion (S.3).
    #[serde(rename = "N")]
    pub chebyshev_order: usize,
    /// Critical Reynolds number of the drag law (S.11).
    #[serde(rename = "Re_cr")]
    pub re_cr: f64,
    /// Time samples per period for the muscle model (C15).
    #[serde(rename = "Nt")]
    pub time_samples: usize,
    /// Minimum tail-to-nose height fraction of d0(x) (S.10): d0 = 0.025 D (1 − e^{−20x/L}).
    pub d0_fraction: f64,
    /// Decay rate of d0(x) (S.10).
    pub d0_decay: f64,
    /// Units of the `hT` variable (C2).
    #[serde(rename = "hT_units")]
    pub tail_amplitude_units: TailAmplitudeUnits,
    /// Apply the boundary-condition correction of ESM 1.2.1 (C12); `false` for checks only.
    pub bc_correction: bool,
    /// Integration constants of the correction (C12).
    pub correction_constants: CorrectionConstants,
    /// Which steady-swimming root is taken (C14).
    pub root_choice: RootChoice,
}

impl Default for ModelConstants {
    fn default() -> Self {
        Self {
            rho: 1000.0,
            nu: 1e-6,
            f0: 150e3,
            v_max: 5.0,
            young_modulus: 1e5,
            nu_b: 1e4,
            mu0: 0.1,
            hill_g: 4.0,
            ps_coeff: 0.1327,
            ps_exponent: 0.80,
            g: 9.81,
            alpha: 35.0,
            lambda_b_over_l: 1.0,
            chebyshev_order: 50,
            re_cr: 5e5,
            time_samples: 64,
            d0_fraction: 0.025,
            d0_decay: 20.0,
            tail_amplitude_units: TailAmplitudeUnits::BodyLengths,
            bc_correction: true,
            correction_constants: CorrectionConstants::Mid,
            root_choice: RootChoice::SmallestAdmissible,
        }
    }
}

/// Keys accepted in `pipeline.yaml`'s `model:` section and in `eval`'s `"params"`.
pub const CONSTANT_KEYS: &[&str] = &[
    "rho",
    "nu",
    "F0",
    "v_max",
    "E",
    "nu_b",
    "mu0",
    "G",
    "Ps_coeff",
    "Ps_exponent",
    "g",
    "alpha",
    "lambda_b_over_L",
    "N",
    "Re_cr",
    "Nt",
    "d0_fraction",
    "d0_decay",
    "hT_units",
    "bc_correction",
    "correction_constants",
    "root_choice",
];

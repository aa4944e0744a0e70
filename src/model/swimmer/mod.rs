//! One evaluation of a swimmer of mass m with the paper's nine variables
//! `ξ = [Re, ĥ_T/L, R0, R1, D/L, B/L, C0, C1, C2]` (ESM 1.3; MODEL.md C2).
//!
//! Order of the computation (paper §2): shape and length from mass (eq. 9, C4–C5), imposed and
//! corrected motion (S.1–S.8, C12), recoil (eq. 2, S.9, C11), the steady-swimming root
//! `F_T = F_D` (C13, C14), the bending moment (eqs. 3–4, C10), the muscle (eqs. 5–7, S.12–S.13,
//! C7, C8, C15), powers, COT (eq. 8), power coefficients and the constraints (7), S.10 (C18).
//!
//! [`Model`] holds everything that depends only on the constants (grid, corrected basis
//! motions, phase tables); [`Model::evaluate`] is a pure function of its inputs. The model also
//! keeps the buffers of finished evaluations and lends them to the next ones (memory only).
//!
//! This file holds the model's API, its errors and the input checks; the evaluation itself is
//! in `kernel.rs`, the refinement of max|μ| (C15) in `refine.rs`, the reused buffers in
//! `workspace.rs`.

mod kernel;
mod refine;
mod workspace;

pub use refine::MuSearch;

use super::chebyshev::BodyGrid;
use super::constants::ModelConstants;
use super::hydro::SteadySwimming;
use super::motion::{envelope_coefficients, envelope_minimum, MotionBasis, MotionSettings};
use super::muscle::PhaseTable;
use super::outputs::Outputs;
use super::shape::{ShapeBasis, ShapeParams, UniformGrid};
use kernel::Stage;
use nalgebra::Complex;
use refine::REFINE_PHASES;
use workspace::WorkspacePool;

type C64 = Complex<f64>;

/// Number of optimisation variables (ESM 1.3).
pub const N_VARIABLES: usize = 9;

/// Names of the nine variables, as in `swimopt eval` input and artefact columns.
pub const VARIABLE_NAMES: [&str; N_VARIABLES] = [
    "Re",
    "hT_over_L",
    "R0",
    "R1",
    "D_over_L",
    "B_over_L",
    "C0",
    "C1",
    "C2",
];

/// Why a swimmer could not be evaluated (never a panic or a NaN result).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    #[error("{field} = {value} is invalid: {reason}")]
    InvalidInput {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("degenerate shape: {0}")]
    DegenerateShape(&'static str),
    #[error("no admissible steady-swimming root ({n_roots} positive real roots, {n_upward} upward crossings)")]
    NoAdmissibleRoot { n_roots: usize, n_upward: usize },
    #[error("non-finite {0}")]
    NonFinite(&'static str),
}

/// Invalid model constants.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("model constant {key} = {value}: {reason}")]
pub struct ConstantsError {
    pub key: &'static str,
    pub value: f64,
    pub reason: &'static str,
}

impl ModelConstants {
    /// Check every constant is in its physical range (used by `swimopt eval` and by the
    /// pipeline's config validation, so both report the same rule).
    pub fn validate(&self) -> Result<(), ConstantsError> {
        let err = |key, value, reason| Err(ConstantsError { key, value, reason });
        let positive: [(&'static str, f64); 11] = [
            ("rho", self.rho),
            ("nu", self.nu),
            ("F0", self.f0),
            ("v_max", self.v_max),
            ("E", self.young_modulus),
            ("mu0", self.mu0),
            ("G", self.hill_g),
            ("g", self.g),
            ("alpha", self.alpha),
            ("lambda_b_over_L", self.lambda_b_over_l),
            ("Re_cr", self.re_cr),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return err(key, value, "must be a finite number > 0");
            }
        }
        // These may be switched off (0).
        let non_negative = [
            ("nu_b", self.nu_b),
            ("Ps_coeff", self.ps_coeff),
            ("d0_decay", self.d0_decay),
        ];
        for (key, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return err(key, value, "must be a finite number >= 0");
            }
        }
        if self.mu0 > 1.0 {
            return err(
                "mu0",
                self.mu0,
                "is a fraction of the cross-section: must lie in (0, 1]",
            );
        }
        if !(self.ps_exponent.is_finite() && self.ps_exponent.abs() <= 5.0) {
            return err("Ps_exponent", self.ps_exponent, "must lie in [-5, 5]");
        }
        if !(self.d0_fraction.is_finite() && (0.0..1.0).contains(&self.d0_fraction)) {
            return err("d0_fraction", self.d0_fraction, "must lie in [0, 1)");
        }
        if !(8..=400).contains(&self.chebyshev_order) {
            return err(
                "N",
                self.chebyshev_order as f64,
                "must be an integer in [8, 400]",
            );
        }
        if !(4..=100_000).contains(&self.time_samples) {
            return err(
                "Nt",
                self.time_samples as f64,
                "must be an integer in [4, 100000]",
            );
        }
        Ok(())
    }
}

/// Distributions along the body for the figures (`swimopt eval --fields`), at the interior nodes.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Fields {
    #[serde(rename = "x_over_L")]
    pub x_over_l: Vec<f64>,
    #[serde(rename = "d_over_L")]
    pub d_over_l: Vec<f64>,
    #[serde(rename = "b_over_L")]
    pub b_over_l: Vec<f64>,
    /// Parametrised envelope r(x)/L.
    #[serde(rename = "r_over_L")]
    pub r_over_l: Vec<f64>,
    /// Total motion amplitude |H(x)|/L.
    #[serde(rename = "H_over_L")]
    pub h_over_l: Vec<f64>,
    /// max_t |μ(x, t)|.
    pub mu_max: Vec<f64>,
    /// max_t |v_r(x, t)|.
    pub vr_max: Vec<f64>,
}

/// The model with everything precomputed that depends only on its constants.
#[derive(Debug, Clone)]
pub struct Model {
    pub constants: ModelConstants,
    pub grid: BodyGrid,
    pub motion: MotionBasis,
    phases: PhaseTable,
    refine_phases: PhaseTable,
    uniform: UniformGrid,
    /// The shape basis at the body grid's nodes.
    body_basis: Vec<ShapeBasis>,
    /// Use the AVX2 build of the evaluation where the CPU has it (true; false only to test
    /// that both builds agree).
    pub vector_build: bool,
    /// Buffers of finished evaluations, lent to the next ones.
    workspaces: WorkspacePool,
}

impl Model {
    /// Build the model; K = 2(N+2)+24 nodes in σ (C5).
    pub fn new(constants: ModelConstants) -> Result<Self, ConstantsError> {
        constants.validate()?;
        let k = 2 * (constants.chebyshev_order + 2) + 24;
        let grid = BodyGrid::new(k);
        let settings = MotionSettings {
            order: constants.chebyshev_order,
            wavelength: constants.lambda_b_over_l,
            alpha: constants.alpha,
            correct: constants.bc_correction,
            constants: constants.correction_constants,
        };
        let motion = MotionBasis::new(settings, &grid.sigma);
        let phases = PhaseTable::new(constants.time_samples);
        let uniform = UniformGrid::new(constants.d0_fraction, constants.d0_decay);

        let body_basis = grid.sigma.iter().map(|&sg| ShapeBasis::at(sg)).collect();
        Ok(Self {
            vector_build: true,
            workspaces: WorkspacePool::default(),
            body_basis,
            constants,
            grid,
            motion,
            phases,
            refine_phases: PhaseTable::new(REFINE_PHASES),
            uniform,
        })
    }

    /// The paper's model.
    pub fn paper() -> Self {
        Self::new(ModelConstants::default()).expect("the paper's constants are valid")
    }

    /// The shape and motion integrity violations of S.10 `(viol_r, viol_d)` (C18), without the
    /// rest of the evaluation: cheap, for resampling offspring (ESM 1.3).
    pub fn integrity_violations(&self, xi: &[f64]) -> (f64, f64) {
        let r = envelope_coefficients(xi[2], xi[3]);
        let shape = ShapeParams {
            tail_height: xi[4],
            width: xi[5],
            coefficients: [xi[6], xi[7], xi[8]],
        };
        (-envelope_minimum(r), shape.grid_measures(&self.uniform).1)
    }

    /// Evaluate one swimmer (all C20 outputs).
    pub fn evaluate(&self, mass: f64, xi: &[f64]) -> Result<Outputs, EvalError> {
        self.evaluate_impl(mass, xi, false, MuSearch::Hierarchical)
            .map(|(o, _)| o)
    }

    /// Evaluate with the muscle sampling of C15 exactly as written (phase samples in f64, every
    /// refinement point): the reference that [`Model::evaluate`]'s f32 samples and faster
    /// search are tested against.
    pub fn evaluate_reference(&self, mass: f64, xi: &[f64]) -> Result<Outputs, EvalError> {
        self.evaluate_impl(mass, xi, false, MuSearch::Exhaustive)
            .map(|(o, _)| o)
    }

    /// Evaluate and also return the distributions along the body.
    pub fn evaluate_with_fields(
        &self,
        mass: f64,
        xi: &[f64],
    ) -> Result<(Outputs, Fields), EvalError> {
        self.evaluate_impl(mass, xi, true, MuSearch::Hierarchical)
            .map(|(o, f)| (o, f.unwrap_or_default()))
    }

    /// The steady-swimming polynomial of a swimmer at its Re (for checks and root scans).
    pub fn steady_swimming(&self, mass: f64, xi: &[f64]) -> Result<SteadySwimming, EvalError> {
        match self.evaluate_stage(mass, xi, false, true, MuSearch::Hierarchical)? {
            Stage::Steady(s) => Ok(s),
            Stage::Done(..) => unreachable!("stop_at_steady returns the polynomial"),
        }
    }

    fn evaluate_impl(
        &self,
        mass: f64,
        xi: &[f64],
        want_fields: bool,
        search: MuSearch,
    ) -> Result<(Outputs, Option<Fields>), EvalError> {
        match self.evaluate_stage(mass, xi, want_fields, false, search)? {
            Stage::Done(o, f) => Ok((o, f)),
            Stage::Steady(_) => unreachable!("runs to the end"),
        }
    }
}

/// Check mass and variables before any computation.
pub fn validate_input(mass: f64, xi: &[f64]) -> Result<(), EvalError> {
    if !(mass.is_finite() && mass > 0.0) {
        return Err(EvalError::InvalidInput {
            field: "m",
            value: mass,
            reason: "the mass must be finite and > 0 kg",
        });
    }
    if xi.len() != N_VARIABLES {
        return Err(EvalError::InvalidInput {
            field: "xi",
            value: xi.len() as f64,
            reason: "xi must have 9 values",
        });
    }
    for (i, &v) in xi.iter().enumerate() {
        if !v.is_finite() {
            return Err(EvalError::InvalidInput {
                field: VARIABLE_NAMES[i],
                value: v,
                reason: "must be finite",
            });
        }
    }
    let positive = [
        (0, "Re"),
        (1, "hT_over_L"),
        (4, "D_over_L"),
        (5, "B_over_L"),
    ];
    for (i, name) in positive {
        if xi[i] <= 0.0 {
            return Err(EvalError::InvalidInput {
                field: name,
                value: xi[i],
                reason: "must be > 0",
            });
        }
    }
    Ok(())
}

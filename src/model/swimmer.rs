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

use super::beam::{bending_moment, BeamInput, BeamWork};
use super::chebyshev::{barycentric_pair, pair_columns, BodyGrid, PairColumns};
use super::constants::{ModelConstants, RootChoice, TailAmplitudeUnits};
use super::drag::{drag_coefficient, friction_coefficient};
use super::hydro::{self, BodyIntegrals, MotionIntegrals, RecoilSystem, SteadySwimming};
use super::motion::{
    envelope, envelope_coefficients, envelope_minimum, MotionBasis, MotionSettings,
};
use super::muscle::{
    lane_argmax, sample_station_columns, station_mu_max_dense, HillConstants, PhaseTable,
    Precision, SampleScratch, Station, StationResults,
};
use super::outputs::Outputs;
use super::shape::{ellipse_perimeter, Section, ShapeBasis, ShapeParams, UniformGrid};
use nalgebra::Complex;
use std::f64::consts::PI;
use std::sync::Mutex;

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

/// The buffers of one evaluation (node distributions, the beam's, the muscle sampling's). They
/// only grow, and every entry an evaluation reads it has written first, so a reused workspace
/// gives the same bits as a fresh one (tested).
#[derive(Debug, Default)]
struct Workspace {
    sections: Vec<Section>,
    area: Vec<f64>,
    added: Vec<f64>,
    inertia: Vec<f64>,
    height: Vec<f64>,
    width: Vec<f64>,
    perimeter: Vec<f64>,
    h: Vec<C64>,
    hs: Vec<C64>,
    hss: Vec<C64>,
    beam: BeamWork,
    moment: Vec<C64>,
    stations: Vec<Station>,
    muscle_scratch: SampleScratch,
    refine_scratch: Vec<f64>,
    mu_node: Vec<f64>,
    vr_node: Vec<f64>,
    p_musc_node: Vec<f64>,
    p_mech_node: Vec<f64>,
    eta_node: Vec<f64>,
    visc: Vec<f64>,
}

/// Workspaces not in use. An evaluation takes one (or makes a new one) and gives it back, so
/// concurrent evaluations never share one; only the memory is reused, never a value.
#[derive(Debug, Default)]
struct WorkspacePool(Mutex<Vec<Workspace>>);

impl WorkspacePool {
    fn take(&self) -> Workspace {
        let mut free = self.0.lock().unwrap_or_else(|e| e.into_inner());
        free.pop().unwrap_or_default()
    }

    fn give(&self, ws: Workspace) {
        let mut free = self.0.lock().unwrap_or_else(|e| e.into_inner());
        free.push(ws);
    }
}

impl Clone for WorkspacePool {
    /// A clone starts empty: buffers are not worth copying.
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// Number of points in σ at which a local maximum of |μ| is refined, and the phases per period
/// there (C15).
const REFINE_POINTS: usize = 21;
const REFINE_PHASES: usize = 128;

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

    /// The evaluation, in an AVX2 build where the CPU has it. Neither build forms fused
    /// multiply–adds (the muscle kernels' explicit `mul_add`s are correctly rounded in both)
    /// and LLVM does not reorder floating-point sums, so both give the same bits
    /// (`tests/model.rs` checks every output on 400 swimmers).
    fn evaluate_stage(
        &self,
        mass: f64,
        xi: &[f64],
        want_fields: bool,
        stop_at_steady: bool,
        search: MuSearch,
    ) -> Result<Stage, EvalError> {
        let mut ws = self.workspaces.take();
        let run = |ws: &mut Workspace| {
            #[cfg(target_arch = "x86_64")]
            if self.vector_build && std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above).
                return unsafe {
                    self.evaluate_stage_avx2(ws, mass, xi, want_fields, stop_at_steady, search)
                };
            }
            self.evaluate_stage_kernel(ws, mass, xi, want_fields, stop_at_steady, search)
        };
        let stage = run(&mut ws);
        self.workspaces.give(ws);
        stage
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn evaluate_stage_avx2(
        &self,
        ws: &mut Workspace,
        mass: f64,
        xi: &[f64],
        want_fields: bool,
        stop_at_steady: bool,
        search: MuSearch,
    ) -> Result<Stage, EvalError> {
        self.evaluate_stage_kernel(ws, mass, xi, want_fields, stop_at_steady, search)
    }

    #[inline(always)]
    fn evaluate_stage_kernel(
        &self,
        ws: &mut Workspace,
        mass: f64,
        xi: &[f64],
        want_fields: bool,
        stop_at_steady: bool,
        search: MuSearch,
    ) -> Result<Stage, EvalError> {
        validate_input(mass, xi)?;
        let Workspace {
            sections,
            area,
            added,
            inertia,
            height,
            width,
            perimeter,
            h,
            hs,
            hss,
            beam,
            moment,
            stations,
            muscle_scratch,
            refine_scratch,
            mu_node,
            vr_node,
            p_musc_node,
            p_mech_node,
            eta_node,
            visc,
        } = ws;
        let c = &self.constants;
        let grid = &self.grid;
        let n = grid.k + 1;
        let last = n - 1;
        let shape = ShapeParams {
            tail_height: xi[4],
            width: xi[5],
            coefficients: [xi[6], xi[7], xi[8]],
        };

        // Geometry (C4, C5, C6), with the volume integral (in node order, as
        // `BodyGrid::integrate`).
        refill(sections, &self.body_basis, |p| {
            Section::new(shape.height_from(p), shape.width_from(p))
        });
        refill(area, sections, |s| s.area);
        refill(added, sections, |s| s.added_mass);
        refill(inertia, sections, |s| s.inertia);
        // The perimeter from height and width laid out as plain arrays, so that its division
        // and square root vectorise (read from the sections directly, the loop stayed scalar).
        refill(height, sections, |s| s.d);
        refill(width, sections, |s| s.b);
        perimeter.resize(n, 0.0);
        for ((p, &d), &b) in perimeter.iter_mut().zip(height.iter()).zip(width.iter()) {
            *p = ellipse_perimeter(d, b);
        }
        let (area, added, inertia) = (&area[..], &added[..], &inertia[..]);
        let [volume_factor, surface_factor] = grid.integrate_each([area, perimeter]);
        if !(volume_factor.is_finite() && volume_factor > 0.0) {
            return Err(EvalError::DegenerateShape(
                "the body volume ∫A dx is not positive",
            ));
        }
        let length = (mass / (c.rho * volume_factor)).cbrt();
        let (dl_max, viol_d) = shape.grid_measures(&self.uniform);

        // Kinematics from Re (C2) and drag (S.11, C13).
        let reynolds = xi[0];
        let speed = reynolds * c.nu / length;
        let cf = friction_coefficient(reynolds, c.re_cr);
        let cd = drag_coefficient(cf, dl_max);

        // Imposed, corrected motion (S.2–S.8, C12), over L.
        let ht = match c.tail_amplitude_units {
            TailAmplitudeUnits::BodyLengths => xi[1],
            TailAmplitudeUnits::Metres => xi[1] / length,
        };
        let r = envelope_coefficients(xi[2], xi[3]);
        let viol_r = -envelope_minimum(r);
        let w = [ht * r[0], ht * r[1], ht * r[2]];
        combine_basis(h, &self.motion.value, w, n);
        combine_basis(hs, &self.motion.slope, w, n);
        combine_basis(hss, &self.motion.curvature, w, n);
        let hss = &hss[..];
        let end = &self.motion.end_residuals;
        let max_curv = hss.iter().fold(0.0f64, |m, v| m.max(v.norm_sqr())).sqrt();
        let bc_residual = (0..4)
            .map(|i| (end[0][i] * w[0] + end[1][i] * w[1] + end[2][i] * w[2]).norm())
            .fold(0.0f64, f64::max)
            / max_curv.max(1e-300);

        // Recoil system (S.9, C11): the moments of the mass distribution and the motion
        // integrals, in one pass (each sum in node order, as `BodyGrid::integrate`).
        let zero = C64::default();
        let mut mass_moments = [0.0; 3];
        let (mut added_total, mut mass_h, mut mass_s_h) = (0.0, zero, zero);
        let (mut added_h, mut added_hs, mut added_s_hs) = (zero, zero, zero);
        let nodes = grid.weight[..n].iter().zip(&grid.s[..n]);
        let fields = area[..n]
            .iter()
            .zip(&added[..n])
            .zip(h[..n].iter().zip(&hs[..n]));
        for ((&wj, &sj), ((&a, &ma), (&hj, &hsj))) in nodes.zip(fields) {
            let md = a + ma;
            mass_moments[0] += md * wj;
            mass_moments[1] += (md * sj) * wj;
            mass_moments[2] += (md * (sj * sj)) * wj;
            added_total += ma * wj;
            mass_h += hj * md * wj;
            mass_s_h += hj * (md * sj) * wj;
            added_h += hj * ma * wj;
            added_hs += hsj * ma * wj;
            added_s_hs += hsj * (ma * sj) * wj;
        }
        let body = BodyIntegrals {
            mass: mass_moments,
            added_mass: added_total,
            added_mass_tail: added[last],
        };
        let motion_int = MotionIntegrals {
            mass_h,
            mass_s_h,
            added_h,
            added_hs,
            added_s_hs,
            tail: h[last],
            tail_slope: hs[last],
        };
        let system = RecoilSystem::new(&body, &motion_int);
        let drag_factor = 0.5 * surface_factor * cd;
        let steady = SteadySwimming::new(
            &system,
            body.added_mass_tail,
            h[last],
            hs[last],
            drag_factor,
        );
        if stop_at_steady {
            return Ok(Stage::Steady(steady));
        }

        // The steady-swimming root (C14).
        let roots = hydro::steady_roots(&steady, c.lambda_b_over_l);
        let chosen = match c.root_choice {
            RootChoice::SmallestAdmissible => roots.admissible.first(),
            RootChoice::LargestAdmissible => roots.admissible.last(),
            RootChoice::SmallestUpward => roots.upward.first(),
        };
        let sigma = match chosen {
            Some(&s) => s,
            None => {
                return Err(EvalError::NoAdmissibleRoot {
                    n_roots: roots.roots.len(),
                    n_upward: roots.upward.len(),
                })
            }
        };
        let omega = sigma * speed / length;
        let (y0, phi) = system.solve(sigma);
        let recoil_residual = system.residual(sigma, y0, phi);
        let tail_imposed = h[last];
        for ((hj, hsj), &sj) in h.iter_mut().zip(hs.iter_mut()).zip(&grid.s[..n]) {
            *hj += y0 + phi * sj;
            *hsj += phi;
        }
        let tail = h[last];
        let tail_slope = hs[last];
        let force_scale = c.rho * speed * speed * length * length;
        let thrust = force_scale * hydro::thrust(body.added_mass_tail, sigma, tail, tail_slope);
        let drag = force_scale * drag_factor;
        let thrust_log_slope = steady.thrust_log_slope(sigma);

        // Bending moment (C10).
        let (m_end, shear_end) = bending_moment(
            grid,
            &BeamInput {
                area,
                added_mass: added,
                inertia,
                h,
                hs,
                hss,
                reduced_frequency: sigma,
                stiffness: C64::new(c.young_modulus, omega * c.nu_b) * length.powi(3),
                dynamic: force_scale * length,
            },
            beam,
            moment,
        );
        let moment = &moment[..];
        let moment_max = moment
            .iter()
            .fold(0.0f64, |m, v| m.max(v.norm_sqr()))
            .sqrt();

        // Muscle (eqs. 5–7, C15) at the interior nodes.
        let hill = HillConstants {
            f0: c.f0,
            v_max: c.v_max,
            g: c.hill_g,
        };
        let station = |m_hat: C64, curv: C64, sec: &Section| {
            muscle_station(m_hat, curv, sec, omega, length, c.mu0)
        };
        // Reused buffers: the stations fill 1..last, the ends (b = 0) are zero.
        for node in [&mut *mu_node, vr_node, p_musc_node, p_mech_node, eta_node] {
            node.resize(n, 0.0);
            node[0] = 0.0;
            node[last] = 0.0;
        }
        stations.resize(last - 1, Station::default());
        let interior = moment[1..last]
            .iter()
            .zip(&hss[1..last])
            .zip(&sections[1..last]);
        for (st, ((&m_hat, &curv), sec)) in stations.iter_mut().zip(interior) {
            *st = station(m_hat, curv, sec);
        }
        // P_mech and max|v_r| are exact in t (C15).
        let results = StationResults {
            mu_max: &mut mu_node[1..last],
            p_musc: &mut p_musc_node[1..last],
            p_mech: &mut p_mech_node[1..last],
            vr_max: &mut vr_node[1..last],
            efficiency: &mut eta_node[1..last],
        };
        let precision = search.precision();
        sample_station_columns(
            stations,
            &hill,
            &self.phases,
            precision,
            muscle_scratch,
            results,
        );
        let eta_local_max = eta_node.iter().fold(0.0f64, |m, &v| m.max(v));
        let vr_max = refine_parabola(&grid.sigma, vr_node);
        let mu_max = self.refine_mu(
            &shape,
            moment,
            hss,
            mu_node,
            omega,
            length,
            &hill,
            search,
            refine_scratch,
        );

        // Powers (C16), over the length.
        visc.resize(n, 0.0);
        for ((v, &i), c) in visc.iter_mut().zip(inertia).zip(hss) {
            *v = i * c.norm_sqr();
        }
        let [musc_integral, mech_integral, visc_integral] =
            grid.integrate_each([p_musc_node, p_mech_node, visc]);
        let p_musc = length * musc_integral;
        let p_mech = length * mech_integral;
        let p_visc = 0.5 * c.nu_b * omega * omega * length.powi(3) * visc_integral;
        let p_hydro =
            force_scale * speed * hydro::hydro_power(body.added_mass_tail, sigma, tail, tail_slope);
        let p_s = c.ps_coeff * mass.powf(c.ps_exponent);
        let p_tot = p_s + p_musc;
        let surface = surface_factor * length * length;
        let p0 = 0.5 * c.rho * surface * speed.powi(3);
        let cot = p_tot / (mass * c.g * speed);
        let period = 2.0 * PI / omega;
        let wave_speed = omega * c.lambda_b_over_l * length / (2.0 * PI);

        let viol_mu = mu_max - 1.0;
        let viol_vr = vr_max - 1.0;
        let viol_max = viol_mu.max(viol_vr).max(viol_r).max(viol_d);
        let feasible = viol_mu <= 0.0 && viol_vr <= 0.0 && viol_r < 0.0 && viol_d <= 0.0;
        let re_laminar = reynolds < c.re_cr;

        let out = Outputs {
            mass,
            length,
            speed,
            reynolds,
            speed_over_length: speed / length,
            omega,
            frequency: omega / (2.0 * PI),
            period,
            reduced_frequency: sigma,
            slip_ratio: speed / wave_speed,
            wave_speed,
            stride_length: speed * period,
            stride_over_length: speed * period / length,
            volume: volume_factor * length.powi(3),
            wetted_surface: surface,
            drag_coefficient: cd,
            friction_coefficient: cf,
            dl_max,
            tail_height: xi[4],
            width: xi[5],
            tail_amplitude_param: ht,
            tail_amplitude_imposed: tail_imposed.norm(),
            tail_amplitude: tail.norm(),
            recoil_y0_over_length: y0.norm(),
            recoil_phi: phi.norm(),
            thrust,
            drag,
            muscle_power: p_musc,
            mechanical_power: p_mech,
            viscous_power: p_visc,
            hydro_power: p_hydro,
            standard_metabolic_rate: p_s,
            total_power: p_tot,
            power_scale: p0,
            cost_of_transport: cot,
            cost_of_transport_norm: cot / (0.33 * mass.powf(-0.24)),
            speed_norm: speed / (0.50 * mass.powf(0.27)),
            power_coefficient_mech: p_mech / p0,
            power_coefficient_musc: p_musc / p0,
            power_coefficient_total: p_tot / p0,
            eta_muscle: p_mech / p_musc,
            eta_local_max,
            eta_hydro_over_musc: p_hydro / p_musc,
            eta_thrust_over_musc: speed * thrust / p_musc,
            eta_froude: speed * thrust / p_hydro,
            mu_max,
            vr_max,
            moment_max,
            viol_mu,
            viol_vr,
            viol_r,
            viol_d,
            viol_max,
            thrust_log_slope,
            thrust_drag_residual: (thrust - drag).abs() / drag,
            bc_residual,
            moment_end_residual: m_end / moment_max,
            shear_end_residual: shear_end / moment_max,
            energy_balance_residual: (p_mech - p_hydro - p_visc).abs() / p_mech.abs(),
            recoil_residual,
            n_roots: roots.roots.len() as u32,
            n_admissible_roots: roots.admissible.len() as u32,
            stable: thrust_log_slope > if re_laminar { 0.5 } else { 0.2 },
            feasible,
        };
        // A finite result is part of the contract; report which quantity broke.
        for (v, &name) in out.values().iter().zip(super::outputs::OUTPUT_NAMES) {
            if !v.is_finite() {
                return Err(EvalError::NonFinite(name));
            }
        }
        let fields = want_fields.then(|| Fields {
            x_over_l: grid.s[1..last].to_vec(),
            d_over_l: sections[1..last].iter().map(|s| s.d).collect(),
            b_over_l: sections[1..last].iter().map(|s| s.b).collect(),
            r_over_l: grid.s[1..last]
                .iter()
                .map(|&s| ht * envelope(r, s))
                .collect(),
            h_over_l: h[1..last].iter().map(|v| v.norm()).collect(),
            mu_max: mu_node[1..last].to_vec(),
            vr_max: vr_node[1..last].to_vec(),
        });
        Ok(Stage::Done(out, fields))
    }

    /// max|μ| with the refinement of C15: every local maximum over the nodes within 2 % of the
    /// largest is re-evaluated on a grid of [`REFINE_POINTS`] points between its neighbours
    /// (barycentric interpolation of M̂ and H'' in σ), with 128 phases per period plus the exact
    /// kink. With [`MuSearch::Exhaustive`] every grid point is evaluated (C15 as written); with
    /// [`MuSearch::Hierarchical`] only 10 of the 21 (every fourth point, then ±2 and ±1 around
    /// the best so far), which finds the same grid maximum whenever the values along the grid
    /// are unimodal (docs/model.md; `tests/model.rs` measures the difference).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn refine_mu(
        &self,
        shape: &ShapeParams,
        moment: &[C64],
        hss: &[C64],
        mu_node: &[f64],
        omega: f64,
        length: f64,
        hill: &HillConstants,
        search: MuSearch,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let grid = &self.grid;
        let last = grid.k;
        let best = mu_node[1..last].iter().fold(0.0f64, |m, &v| m.max(v));
        let mut result = best;
        // The phase samples' buffer, then M̂ and H'' as columns for the interpolation.
        let phases = self.refine_phases.len();
        scratch.resize(phases + 4 * moment.len(), 0.0);
        let (scratch, columns) = scratch.split_at_mut(phases);
        let at = RefineInputs {
            shape,
            values: pair_columns(moment, hss, columns),
            omega,
            length,
            hill,
        };
        for j in 1..last {
            let v = mu_node[j];
            let is_local_max = v >= mu_node[j - 1] && v >= mu_node[j + 1];
            if !is_local_max || v < 0.98 * best {
                continue;
            }
            let (a, b) = (grid.sigma[j - 1], grid.sigma[j + 1]);
            let sigma_at = |i: usize| a + (b - a) * i as f64 / (REFINE_POINTS - 1) as f64;
            match search {
                MuSearch::Exhaustive => {
                    for i in 0..REFINE_POINTS {
                        let v = self.refine_point(&at, j, sigma_at(i), scratch);
                        result = result.max(v);
                    }
                }
                MuSearch::Hierarchical => {
                    // Every fourth point, then ±2 and ±1 around the best so far; ties keep
                    // the first (lowest i), as a scan would. One call site, so that the
                    // point's evaluation is inlined into the vector build.
                    let mut values = [f64::NAN; REFINE_POINTS];
                    let mut best_i: usize = 0;
                    const COARSE: usize = REFINE_POINTS.div_ceil(4);
                    for stage in 0..3 {
                        let mut points = [None; COARSE];
                        if stage == 0 {
                            for (k, p) in points.iter_mut().enumerate() {
                                *p = Some(4 * k).filter(|&i| i < REFINE_POINTS);
                            }
                        } else {
                            let (centre, step) = (best_i, [2, 1][stage - 1]);
                            points[0] = centre.checked_sub(step);
                            points[1] = Some(centre + step).filter(|&i| i < REFINE_POINTS);
                        }
                        for i in points.into_iter().flatten() {
                            if values[i].is_nan() {
                                values[i] = self.refine_point(&at, j, sigma_at(i), scratch);
                            }
                            let (v, b) = (values[i], values[best_i]);
                            if b.is_nan() || v > b || (v == b && i < best_i) {
                                best_i = i;
                            }
                        }
                    }
                    result = result.max(values[best_i]);
                }
            }
        }
        result
    }
}

impl Model {
    /// max_t |μ| at σ = `sg` of the refinement grid around node `j` (0 where b = 0 or outside
    /// the body).
    #[inline(always)]
    fn refine_point(&self, at: &RefineInputs<'_>, j: usize, sg: f64, scratch: &mut [f64]) -> f64 {
        if sg <= 0.0 || sg >= 1.0 {
            return 0.0;
        }
        let grid = &self.grid;
        let basis = ShapeBasis::at(sg);
        let sec = Section::new(at.shape.height_from(&basis), at.shape.width_from(&basis));
        if sec.b <= 0.0 || sec.area <= 0.0 {
            return 0.0;
        }
        // sg lies between the neighbours of node j (the last point may round an ulp past
        // σ_{j+1}; no other node is that close), so only these three can equal it.
        let bracket = j - 1..j + 2;
        let (nodes, weights) = (&grid.sigma, &grid.barycentric);
        let [m_hat, curv] = barycentric_pair(nodes, weights, at.values, sg, bracket);
        let st = muscle_station(m_hat, curv, &sec, at.omega, at.length, self.constants.mu0);
        station_mu_max_dense(&st, at.hill, &self.refine_phases, scratch)
    }
}

/// `Σ_i w_i b_i` at the first `n` nodes, into `out`: the corrected motion from its basis
/// motions (linear in R0, R1, R2). A function, not a closure: called three times, the closure
/// was compiled out of line, for the baseline CPU. Zipped slices, not indices: without bounds
/// checks the loop vectorises.
#[inline(always)]
fn combine_basis(out: &mut Vec<C64>, basis: &[Vec<C64>; 3], w: [f64; 3], n: usize) {
    out.resize(n, C64::default());
    let basis = basis[0][..n].iter().zip(&basis[1][..n]).zip(&basis[2][..n]);
    for (o, ((&b0, &b1), &b2)) in out.iter_mut().zip(basis) {
        *o = b0 * w[0] + b1 * w[1] + b2 * w[2];
    }
}

/// What [`Model::refine_point`] needs of one evaluation: the shape, the bending moment M̂ [N m]
/// and curvature H''·L at the nodes (in this order, as columns), ω [1/s], L [m] and the Hill
/// constants.
#[derive(Clone, Copy)]
struct RefineInputs<'a> {
    shape: &'a ShapeParams,
    values: PairColumns<'a>,
    omega: f64,
    length: f64,
    hill: &'a HillConstants,
}

/// How the muscle sampling of C15 is computed: the refinement of max|μ| (`Model::refine_mu`, C15)
/// and the precision of the phase samples ([`Precision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuSearch {
    /// Every point of the 21-point grid, phase samples in f64 (C15 as written): the reference.
    Exhaustive,
    /// 10 of the 21 points (the same maximum for unimodal values) and phase samples in f32
    /// (the default; within 1e-4 of the reference, issue 2's criterion, measured in
    /// `tests/model.rs`).
    Hierarchical,
}

impl MuSearch {
    /// The precision of the phase samples.
    fn precision(self) -> Precision {
        match self {
            MuSearch::Exhaustive => Precision::Double,
            MuSearch::Hierarchical => Precision::Single,
        }
    }
}

/// Where [`Model::evaluate_stage`] stopped (transient, returned by value: boxing the larger
/// variant would cost an allocation per evaluation for nothing).
#[allow(clippy::large_enum_variant)]
enum Stage {
    Steady(SteadySwimming),
    Done(Outputs, Option<Fields>),
}

/// The muscle station at a section (C7): bending moment `m_hat` [N m], curvature rate
/// `iω H''/L` from the curvature `curv` = H''·L of the motion over L [1/(m s)], half width
/// `b/2` [m] and muscle area `A_m = μ0 A/2` [m²].
#[inline(always)]
fn muscle_station(
    m_hat: C64,
    curv: C64,
    sec: &Section,
    omega: f64,
    length: f64,
    mu0: f64,
) -> Station {
    let rate_scale = omega / length;
    Station {
        moment: m_hat,
        curvature_rate: C64::new(-curv.im * rate_scale, curv.re * rate_scale),
        half_width: 0.5 * sec.b * length,
        muscle_area: 0.5 * mu0 * sec.area * length * length,
    }
}

/// Make `buf` hold `value(x)` for each `x` of `source` (keeping its allocation). A plain
/// zipped loop: without bounds checks it can vectorise, and it is compiled into the
/// evaluation's AVX2 build (`Vec::extend` runs a separately compiled fold).
#[inline(always)]
fn refill<T: Copy + Default, S>(buf: &mut Vec<T>, source: &[S], value: impl Fn(&S) -> T) {
    buf.resize(source.len(), T::default());
    for (b, x) in buf.iter_mut().zip(source) {
        *b = value(x);
    }
}

/// Maximum of node values refined by a parabola through the three nodes around the discrete
/// maximum (abscissa σ; C15).
#[inline(always)]
fn refine_parabola(x: &[f64], v: &[f64]) -> f64 {
    if v.len() < 3 {
        return f64::NEG_INFINITY;
    }
    // The first maximum over the interior nodes (index 0 there is node 1).
    let (inner, best) = lane_argmax(&v[1..v.len() - 1]);
    let jm = inner + 1;
    if jm <= 1 || jm + 2 >= v.len() {
        return best;
    }
    let (x0, x1, x2) = (x[jm - 1], x[jm], x[jm + 1]);
    let (y0, y1, y2) = (v[jm - 1], v[jm], v[jm + 1]);
    // Vertex of the interpolating parabola (unequal spacing).
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let a = (d12 - d01) / (x2 - x0);
    if a >= 0.0 {
        return best;
    }
    let xv = 0.5 * (x0 + x1) - d01 / (2.0 * a);
    if xv < x0 || xv > x2 {
        return best;
    }
    let yv = y1 + d01 * (xv - x1) + a * (xv - x0) * (xv - x1);
    best.max(yv)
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

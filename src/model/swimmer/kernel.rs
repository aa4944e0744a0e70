//! The evaluation kernel (paper §2 in order): geometry and length from mass (eq. 9, C4–C6),
//! drag (S.11, C13), the corrected motion (S.2–S.8, C12), recoil (eq. 2, S.9, C11), the
//! steady-swimming root (C13, C14), the bending moment (eqs. 3–4, C10), the muscle (eqs. 5–7,
//! C15), powers (C16), COT (eq. 8) and the constraints (7), S.10 (C18); with its AVX2 build.

use super::refine::{muscle_station, refine_parabola, MuSearch};
use super::workspace::Workspace;
use super::{validate_input, EvalError, Fields, Model, C64};
use crate::model::beam::{bending_moment, BeamInput};
use crate::model::constants::{RootChoice, TailAmplitudeUnits};
use crate::model::drag::{drag_coefficient, friction_coefficient};
use crate::model::hydro::{self, BodyIntegrals, MotionIntegrals, RecoilSystem, SteadySwimming};
use crate::model::motion::{envelope, envelope_coefficients, envelope_minimum};
use crate::model::muscle::{sample_station_columns, HillConstants, Station, StationResults};
use crate::model::outputs::Outputs;
use crate::model::shape::{ellipse_perimeter, Section, ShapeParams};
use std::f64::consts::PI;

/// Where [`Model::evaluate_stage`] stopped (transient, returned by value: boxing the larger
/// variant would cost an allocation per evaluation for nothing).
#[allow(clippy::large_enum_variant)]
pub(super) enum Stage {
    Steady(SteadySwimming),
    Done(Outputs, Option<Fields>),
}

impl Model {
    /// The evaluation, in an AVX2 build where the CPU has it. Neither build forms fused
    /// multiply–adds (the muscle kernels' explicit `mul_add`s are correctly rounded in both)
    /// and LLVM does not reorder floating-point sums, so both give the same bits
    /// (`tests/model.rs` checks every output on 400 swimmers).
    pub(super) fn evaluate_stage(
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
        for (v, &name) in out.values().iter().zip(crate::model::outputs::OUTPUT_NAMES) {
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

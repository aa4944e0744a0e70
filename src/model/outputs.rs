//! The outputs of one evaluation (MODEL.md C20), declared once so that the JSON keys and the
//! Parquet column names are exactly C20's spellings.

/// Declares [`Outputs`] with its real-valued fields and their C20 names and units.
macro_rules! outputs {
    ($( $(#[$doc:meta])* $field:ident => $name:literal ),* $(,)?) => {
        /// Every real-valued output of one evaluation (C20). Names in `OUTPUT_NAMES`.
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct Outputs {
            $( $(#[$doc])* pub $field: f64, )*
            /// Number of distinct positive real roots of the steady-swimming equation (C14).
            pub n_roots: u32,
            /// Number of admissible roots (slip < 1, upward crossing; C14).
            pub n_admissible_roots: u32,
            /// Whether the chosen root is a stable speed (C14).
            pub stable: bool,
            /// All constraints of (7) and S.10 satisfied (C18).
            pub feasible: bool,
        }

        /// C20 names of the real-valued outputs, in declaration order.
        pub const OUTPUT_NAMES: &[&str] = &[$($name),*];

        impl Outputs {
            /// The real-valued outputs in the order of [`OUTPUT_NAMES`].
            pub fn values(&self) -> Vec<f64> {
                vec![$(self.$field),*]
            }
        }
    };
}

outputs! {
    /// Body mass m \[kg\] (the input, echoed).
    mass => "m",
    /// Body length L \[m\] (C5).
    length => "L",
    /// Swimming speed U [m/s].
    speed => "U",
    /// Reynolds number UL/ν.
    reynolds => "Re",
    /// Relative speed U/L [body lengths/s].
    speed_over_length => "U_over_L",
    /// Tail-beat angular frequency ω [rad/s].
    omega => "omega",
    /// Tail-beat frequency ω/2π \[Hz\].
    frequency => "f",
    /// Tail-beat period T = 2π/ω \[s\].
    period => "T",
    /// Reduced frequency ωL/U.
    reduced_frequency => "reduced_freq",
    /// Slip ratio U/c.
    slip_ratio => "slip_ratio",
    /// Body-wave speed c = ωλ_b/2π [m/s].
    wave_speed => "wave_speed",
    /// Stride length λ_S = UT \[m\].
    stride_length => "stride_length",
    /// λ_S/L.
    stride_over_length => "stride_over_L",
    /// Body volume \[m³\].
    volume => "volume",
    /// Wetted surface S \[m²\] (C5).
    wetted_surface => "S",
    /// Drag coefficient C_D (S.11).
    drag_coefficient => "C_D",
    /// Friction coefficient C_f (S.11).
    friction_coefficient => "C_f",
    /// Largest lateral dimension over L, D_L (C13).
    dl_max => "DL_max",
    /// Tail height D/L (input).
    tail_height => "D_over_L",
    /// Width parameter B/L (input).
    width => "B_over_L",
    /// Parametrised tail amplitude ĥ_T/L (C17).
    tail_amplitude_param => "hT_param_over_L",
    /// Imposed tail amplitude after the BC correction |Ĥ_corr(L)|/L (C17).
    tail_amplitude_imposed => "hT_imposed_over_L",
    /// Total tail amplitude with recoil |H(L)|/L: the paper's h_T/L (C17).
    tail_amplitude => "hT_total_over_L",
    /// Lateral recoil amplitude |Y|/L.
    recoil_y0_over_length => "recoil_y0_over_L",
    /// Angular recoil amplitude |Φ| \[rad\].
    recoil_phi => "recoil_phi",
    /// Mean thrust F_T \[N\].
    thrust => "F_T",
    /// Mean drag F_D \[N\].
    drag => "F_D",
    /// Metabolic power of the swimming muscles, length-integrated and period-mean \[W\].
    muscle_power => "P_musc",
    /// Mechanical power of the muscles ∫ mean(M ∂t h'') dx \[W\] (C7).
    mechanical_power => "P_mech",
    /// Visco-elastic dissipation \[W\] (C16).
    viscous_power => "P_visc",
    /// Lighthill's hydrodynamic rate of working \[W\] (C16).
    hydro_power => "P_hydro",
    /// Standard metabolic rate P_s \[W\].
    standard_metabolic_rate => "P_s",
    /// Total metabolic power P_s + P_musc \[W\].
    total_power => "P_tot",
    /// Power scale P0 = ½ρSU³ \[W\].
    power_scale => "P0",
    /// Cost of transport (eq. 8).
    cost_of_transport => "COT",
    /// COT/(0.33 m^−0.24) (ESM 1.3).
    cost_of_transport_norm => "COT_norm",
    /// U/(0.50 m^0.27) (ESM 1.3).
    speed_norm => "U_norm",
    /// Power coefficient C_P^M = P_mech/P0.
    power_coefficient_mech => "C_P_M",
    /// Power coefficient C_P^T = P_musc/P0.
    power_coefficient_musc => "C_P_T",
    /// (P_musc + P_s)/P0.
    power_coefficient_total => "C_P_tot",
    /// Muscle efficiency P_mech/P_musc (C16).
    eta_muscle => "eta_muscle",
    /// Maximum local muscle efficiency η_M' (ESM 3.3, C16).
    eta_local_max => "eta_local_max",
    /// P_hydro/P_musc.
    eta_hydro_over_musc => "eta_hydro_over_musc",
    /// U F_T/P_musc.
    eta_thrust_over_musc => "eta_thrust_over_musc",
    /// Froude efficiency U F_T/P_hydro.
    eta_froude => "eta_froude",
    /// max |μ| over x and t (C15).
    mu_max => "mu_max",
    /// max |v_r| over x and t (C15).
    vr_max => "vr_max",
    /// max |M| over x and t [N m].
    moment_max => "M_max",
    /// max|μ| − 1 (C18).
    viol_mu => "viol_mu",
    /// max|v_r| − 1 (C18).
    viol_vr => "viol_vr",
    /// −min r/ĥ_T (C18).
    viol_r => "viol_r",
    /// max (d0 − d)/D (C18).
    viol_d => "viol_d",
    /// Largest of the four violations (C18).
    viol_max => "viol_max",
    /// σ̃ F_T'/F_T at the chosen root (C14).
    thrust_log_slope => "thrust_log_slope",
    /// |F_T − F_D|/F_D at the chosen root.
    thrust_drag_residual => "thrust_drag_residual",
    /// max of |h''|, |h'''| at both ends over max|h''| after the correction.
    bc_residual => "bc_residual_after_correction",
    /// |M(L)|/max|M|.
    moment_end_residual => "M_end_residual",
    /// L|M'(L)|/max|M|.
    shear_end_residual => "dMdx_end_residual",
    /// |P_mech − P_hydro − P_visc|/P_mech.
    energy_balance_residual => "energy_balance_residual",
    /// Residual of the force and moment balance (2) at the chosen root, relative to the imposed
    /// terms (an extra self-check beyond C20).
    recoil_residual => "recoil_residual",
}

/// Names of the non-real outputs, in the order they are written after [`OUTPUT_NAMES`].
pub const FLAG_NAMES: &[&str] = &["n_roots", "n_admissible_roots", "stable", "feasible"];

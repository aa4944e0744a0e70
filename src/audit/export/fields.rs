//! The data dictionary of the export: unit and description of every column the exported
//! tables can have. Model outputs carry exactly C20's names (MODEL.md; `model::OUTPUT_NAMES`,
//! `model::FLAG_NAMES`), the optimisation variables `model::VARIABLE_NAMES`; units follow the
//! doc comments of `model::outputs` and are written as UCUM-like strings (`kg`, `m/s`, `W`,
//! `N.m`; `1` for a dimensionless number; none for text and flags). A test checks that every
//! name the model declares is here, so the dictionary cannot fall behind the model.

/// Unit and description of a column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldDoc {
    /// The unit (`None`: text, a flag or a count).
    pub unit: Option<&'static str>,
    /// What the column holds.
    pub description: String,
}

fn doc(unit: &'static str, description: &str) -> FieldDoc {
    FieldDoc {
        unit: (!unit.is_empty()).then_some(unit),
        description: description.to_string(),
    }
}

/// The C20 outputs, the optimisation variables and the population table's own columns.
const ORGANISM: &[(&str, &str, &str)] = &[
    (
        "seed",
        "",
        "the seed of the MO-CMA-ES run (sweep) the organism comes from",
    ),
    ("m", "kg", "body mass m"),
    (
        "index",
        "",
        "the organism's index in its sweep's final population",
    ),
    (
        "log10_Re",
        "1",
        "optimiser coordinate 0: log10 of the Reynolds number",
    ),
    (
        "Re",
        "1",
        "Reynolds number U L/nu (variable xi_0; also the C20 output)",
    ),
    (
        "hT_over_L",
        "1",
        "parametrised tail amplitude h_T/L (variable xi_1, MODEL.md C2)",
    ),
    (
        "R0",
        "1",
        "envelope coefficient R0 (variable xi_2; R2 = 1 - R0 - R1)",
    ),
    ("R1", "1", "envelope coefficient R1 (variable xi_3)"),
    (
        "D_over_L",
        "1",
        "tail height D/L (variable xi_4; also the C20 output)",
    ),
    (
        "B_over_L",
        "1",
        "width parameter B/L (variable xi_5; also the C20 output)",
    ),
    ("C0", "1", "shape coefficient C0 (variable xi_6, eq. 9)"),
    ("C1", "1", "shape coefficient C1 (variable xi_7, eq. 9)"),
    ("C2", "1", "shape coefficient C2 (variable xi_8, eq. 9)"),
    ("L", "m", "body length L (C5)"),
    ("U", "m/s", "swimming speed U"),
    (
        "U_over_L",
        "1/s",
        "relative speed U/L in body lengths per second",
    ),
    ("omega", "rad/s", "tail-beat angular frequency omega"),
    ("f", "Hz", "tail-beat frequency omega/(2 pi)"),
    ("T", "s", "tail-beat period T = 2 pi/omega"),
    ("reduced_freq", "1", "reduced frequency omega L/U"),
    ("slip_ratio", "1", "slip ratio U/c"),
    (
        "wave_speed",
        "m/s",
        "body-wave speed c = omega lambda_b/(2 pi)",
    ),
    ("stride_length", "m", "stride length lambda_S = U T"),
    (
        "stride_over_L",
        "1",
        "stride length over body length lambda_S/L",
    ),
    ("volume", "m3", "body volume"),
    ("S", "m2", "wetted surface S (C5)"),
    ("C_D", "1", "drag coefficient C_D (S.11)"),
    ("C_f", "1", "friction coefficient C_f (S.11)"),
    ("DL_max", "1", "largest lateral dimension over L, D_L (C13)"),
    (
        "hT_param_over_L",
        "1",
        "parametrised tail amplitude over L (C17)",
    ),
    (
        "hT_imposed_over_L",
        "1",
        "imposed tail amplitude after the boundary-condition correction over L (C17)",
    ),
    (
        "hT_total_over_L",
        "1",
        "total tail amplitude with recoil |H(L)|/L: the paper's h_T/L (C17)",
    ),
    ("recoil_y0_over_L", "1", "lateral recoil amplitude |Y|/L"),
    ("recoil_phi", "rad", "angular recoil amplitude |Phi|"),
    ("F_T", "N", "mean thrust F_T"),
    ("F_D", "N", "mean drag F_D"),
    (
        "P_musc",
        "W",
        "metabolic power of the swimming muscles, length-integrated and period-mean",
    ),
    ("P_mech", "W", "mechanical power of the muscles (C7)"),
    ("P_visc", "W", "visco-elastic dissipation (C16)"),
    (
        "P_hydro",
        "W",
        "Lighthill's hydrodynamic rate of working (C16)",
    ),
    ("P_s", "W", "standard metabolic rate P_s"),
    ("P_tot", "W", "total metabolic power P_s + P_musc"),
    ("P0", "W", "power scale P0 = rho S U^3/2"),
    ("COT", "1", "cost of transport P_tot/(m g U) (eq. 8)"),
    (
        "COT_norm",
        "1",
        "normalised cost of transport COT/(0.33 m^-0.24) (ESM 1.3)",
    ),
    ("U_norm", "1", "normalised speed U/(0.50 m^0.27) (ESM 1.3)"),
    ("C_P_M", "1", "power coefficient C_P^M = P_mech/P0"),
    ("C_P_T", "1", "power coefficient C_P^T = P_musc/P0"),
    ("C_P_tot", "1", "power coefficient (P_musc + P_s)/P0"),
    ("eta_muscle", "1", "muscle efficiency P_mech/P_musc (C16)"),
    (
        "eta_local_max",
        "1",
        "maximum local muscle efficiency eta_M' (ESM 3.3, C16)",
    ),
    ("eta_hydro_over_musc", "1", "P_hydro/P_musc"),
    ("eta_thrust_over_musc", "1", "U F_T/P_musc"),
    ("eta_froude", "1", "Froude efficiency U F_T/P_hydro"),
    (
        "mu_max",
        "1",
        "max |mu| over x and t: muscle stress over F0 (C15)",
    ),
    (
        "vr_max",
        "1",
        "max |v_r| over x and t: contraction velocity over v_max (C15)",
    ),
    ("M_max", "N.m", "max |M| over x and t: bending moment"),
    ("viol_mu", "1", "constraint violation max|mu| - 1 (C18)"),
    ("viol_vr", "1", "constraint violation max|v_r| - 1 (C18)"),
    ("viol_r", "1", "constraint violation -min r/h_T (C18)"),
    ("viol_d", "1", "constraint violation max (d0 - d)/D (C18)"),
    (
        "viol_max",
        "1",
        "largest of the four constraint violations (C18)",
    ),
    (
        "thrust_log_slope",
        "1",
        "sigma F_T'/F_T at the chosen root (C14)",
    ),
    (
        "thrust_drag_residual",
        "1",
        "self-check |F_T - F_D|/F_D at the chosen root",
    ),
    (
        "bc_residual_after_correction",
        "1",
        "self-check: largest |h''|, |h'''| at both ends over max|h''| after the correction",
    ),
    ("M_end_residual", "1", "self-check |M(L)|/max|M|"),
    ("dMdx_end_residual", "1", "self-check L|M'(L)|/max|M|"),
    (
        "energy_balance_residual",
        "1",
        "self-check |P_mech - P_hydro - P_visc|/P_mech",
    ),
    (
        "recoil_residual",
        "1",
        "self-check: residual of the recoil force and moment balance",
    ),
    (
        "n_roots",
        "",
        "number of distinct positive real roots of the steady-swimming equation (C14)",
    ),
    (
        "n_admissible_roots",
        "",
        "number of admissible roots (slip < 1, upward crossing; C14)",
    ),
    (
        "stable",
        "",
        "whether the chosen root is a stable speed (C14)",
    ),
    (
        "feasible",
        "",
        "all constraints of (7) and S.10 satisfied (C18)",
    ),
    ("ok", "", "the organism could be evaluated"),
    ("error", "", "the evaluation error, empty when ok"),
    ("u_opt", "", "the U-optimal organism of Pi(m) (largest U)"),
    (
        "cot_opt",
        "",
        "the COT-optimal organism of Pi(m) (smallest COT)",
    ),
    (
        "front_row",
        "",
        "row of the organism in Pi(m) (0 = smallest U); with m the key of `fronts`",
    ),
    (
        "optimum",
        "",
        "which optimum: `U` (largest U) or `COT` (smallest COT)",
    ),
    (
        "n_seeds",
        "",
        "number of seeds whose own fronts give the seed spread (0: no seed spread stored)",
    ),
];

/// Columns whose meaning depends on the table.
const BY_TABLE: &[(&str, &str, &str, &str)] = &[
    (
        "fits",
        "optimum",
        "",
        "the optimum fitted: `u_opt` (U-optimal organisms) or `cot_opt` (COT-optimal)",
    ),
    (
        "fits",
        "quantity",
        "",
        "the fitted quantity q (a C20 name; its unit is the prefactor's)",
    ),
    (
        "fits",
        "segment",
        "",
        "mass range: `below` or `above` the transition region R_T, or `all` when there is none",
    ),
    (
        "fits",
        "n",
        "",
        "number of masses fitted (0 when fewer than 2)",
    ),
    ("fits", "m_min", "kg", "smallest fitted mass"),
    ("fits", "m_max", "kg", "largest fitted mass"),
    (
        "fits",
        "exponent",
        "1",
        "exponent b of the power law q = a m^b (least squares in log10 m, log10 q)",
    ),
    (
        "fits",
        "exponent_lo",
        "1",
        "lower end of b's confidence interval (Student's t, stages.allometry.confidence)",
    ),
    (
        "fits",
        "exponent_hi",
        "1",
        "upper end of b's confidence interval",
    ),
    (
        "fits",
        "prefactor",
        "",
        "prefactor a: q at m = 1 kg, in the unit of `quantity`",
    ),
    (
        "fits",
        "prefactor_lo",
        "",
        "lower end of a's confidence interval, in the unit of `quantity`",
    ),
    (
        "fits",
        "prefactor_hi",
        "",
        "upper end of a's confidence interval, in the unit of `quantity`",
    ),
    (
        "fits",
        "r2",
        "1",
        "coefficient of determination of the log-log fit",
    ),
    (
        "similarity",
        "outline",
        "",
        "the outline file (data/outlines/<outline>.csv)",
    ),
    ("similarity", "species", "", "common name of the species"),
    (
        "similarity",
        "scientific_name",
        "",
        "scientific name of the species",
    ),
    (
        "similarity",
        "specimen_length_m",
        "m",
        "length of the specimen drawn (NaN if unknown)",
    ),
    (
        "similarity",
        "m_specimen",
        "kg",
        "the specimen's mass 12.62 L^3.11 (NaN without a length)",
    ),
    ("similarity", "m_lo", "kg", "smallest study mass compared"),
    ("similarity", "m_hi", "kg", "largest study mass compared"),
    ("similarity", "n_masses", "", "number of masses compared"),
    (
        "similarity",
        "n_organisms",
        "",
        "number of organisms compared",
    ),
    (
        "similarity",
        "S",
        "1",
        "shape similarity S of the best match (Appendix A(c)), 1 = identical",
    ),
    (
        "similarity",
        "m",
        "kg",
        "mass of the best-matching organism's front Pi(m)",
    ),
    (
        "similarity",
        "front_row",
        "",
        "row of the best-matching organism in `fronts` (with m)",
    ),
    (
        "claims",
        "id",
        "",
        "the claim's identifier (docs/report.md)",
    ),
    ("claims", "section", "", "where the paper makes it"),
    (
        "claims",
        "verdict",
        "",
        "`reproduced`, `partly`, `not reproduced` or `not testable`",
    ),
    ("claims", "rule", "", "the rule the verdict follows"),
    ("claims", "measured", "", "what the run measured, in words"),
    (
        "claims",
        "cause",
        "",
        "why a partly or not reproduced claim differs: `model`, `convergence`, `range` or \
         `unknown` (report.json's `why_differs`, with its evidence); empty for the others",
    ),
    ("claims", "statement", "", "the paper's statement, quoted"),
    (
        "claims",
        "numbers",
        "",
        "the values behind `measured`, as a JSON object (NaN as null)",
    ),
];

/// The unit and description of column `name` of table `table` (`fronts`, `optima`,
/// `seed_optima`, `fits`, `similarity`, `claims`); `None` for a column the dictionary does not
/// know.
pub fn field_doc(table: &str, name: &str) -> Option<FieldDoc> {
    if let Some((_, _, u, d)) = BY_TABLE
        .iter()
        .find(|(t, n, _, _)| *t == table && *n == name)
    {
        return Some(doc(u, d));
    }
    if let Some(d) = spread_doc(name) {
        return Some(d);
    }
    let (_, u, d) = ORGANISM.iter().find(|(n, _, _)| *n == name)?;
    let d = match table {
        "seed_optima" if name == "optimum" => {
            "which optimum of the seed's own front: `U` (largest U) or `COT` (smallest COT)"
        }
        _ => d,
    };
    Some(doc(u, d))
}

/// `<q>_seed_min` / `<q>_seed_max`: the spread over seeds of quantity q.
fn spread_doc(name: &str) -> Option<FieldDoc> {
    let (q, end) = name
        .strip_suffix("_seed_min")
        .map(|q| (q, "smallest"))
        .or_else(|| name.strip_suffix("_seed_max").map(|q| (q, "largest")))?;
    let (_, u, _) = ORGANISM.iter().find(|(n, _, _)| *n == q)?;
    Some(doc(
        u,
        &format!(
            "{end} {q} of this optimum over the seeds, each seed's own front giving its own \
             optimum (null: no seed spread stored)"
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{FLAG_NAMES, OUTPUT_NAMES, VARIABLE_NAMES};

    #[test]
    fn every_c20_output_flag_and_variable_is_documented_with_a_unit() {
        for n in OUTPUT_NAMES.iter().chain(VARIABLE_NAMES.iter()) {
            let d = field_doc("fronts", n).unwrap_or_else(|| panic!("{n} undocumented"));
            assert!(d.unit.is_some(), "{n} has no unit");
            assert!(!d.description.is_empty());
        }
        for n in FLAG_NAMES {
            assert!(field_doc("fronts", n).is_some(), "{n} undocumented");
        }
    }

    #[test]
    fn spread_columns_take_their_quantitys_unit() {
        let d = field_doc("optima", "U_seed_max").unwrap();
        assert_eq!(d.unit, Some("m/s"));
        assert!(d.description.starts_with("largest U"));
        assert_eq!(field_doc("optima", "nonsense_seed_min"), None);
        assert_eq!(field_doc("fits", "exponent").unwrap().unit, Some("1"));
        assert_eq!(field_doc("similarity", "m").unwrap().unit, Some("kg"));
    }
}

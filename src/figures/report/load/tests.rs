//! The `check` frame of `alternatives[m]` (interface 1) as the report reads it, and the
//! `cmaes_check` of report.json (interface 4) built from it or, without it, from `optima`.

use super::load_check;
use crate::figures::report::checks::{MassData, Organism, Study};
use crate::figures::report::render::cmaes_check;
use crate::stages::common::FrameBuilder;
use polars_core::prelude::DataFrame;
use std::collections::BTreeMap;

/// A check frame with the columns of interface 1; rows in the order COT, U (the reader must
/// find them by `quantity`, not by position).
fn check_frame() -> DataFrame {
    FrameBuilder::new()
        .str("quantity", vec!["COT".into(), "U".into()])
        .f64("pi", vec![0.20, 1.50])
        .f64("independent", vec![0.21, 1.53])
        .f64("polish", vec![0.19, 1.49])
        .f64("best", vec![0.19, 1.53])
        .f64("gain_independent", vec![-0.05, 0.02])
        .f64("gain_polish", vec![0.05, -1.0 / 150.0])
        .f64("gain_best", vec![0.05, 0.02])
        .u64("independent_evaluations", vec![12_000, 11_000])
        .u64("polish_evaluations", vec![3_000, 2_500])
        .bool("independent_feasible", vec![true, true])
        .bool("polish_feasible", vec![true, false])
        .build()
        .unwrap()
}

fn organism(u: f64, cot: f64, feasible: bool) -> Organism {
    Organism {
        q: BTreeMap::from([("U".to_string(), u), ("COT".to_string(), cot)]),
        feasible,
        ..Default::default()
    }
}

/// A mass whose Π has the ends U = 1.5 m/s and COT = 0.2, and CMA-ES optima U = 1.6 (feasible)
/// and COT = 0.1 (infeasible).
fn mass(check: Option<&DataFrame>) -> MassData {
    MassData {
        m: 1.0,
        front: vec![organism(1.5, 0.3, true), organism(1.0, 0.2, true)],
        u_opt: Some(0),
        cot_opt: Some(1),
        alternatives: BTreeMap::from([
            ("U".to_string(), organism(1.6, 0.4, true)),
            ("COT".to_string(), organism(0.9, 0.1, false)),
        ]),
        check: check.map(|f| load_check(f).unwrap()),
        ..Default::default()
    }
}

#[test]
fn the_check_frame_is_read_by_quantity_with_every_column() {
    let c = load_check(&check_frame()).unwrap();
    let u = c.u.expect("the U row");
    assert_eq!(
        (u.pi, u.independent, u.polish, u.best),
        (1.50, 1.53, 1.49, 1.53)
    );
    assert_eq!((u.gain_independent, u.gain_best), (0.02, 0.02));
    assert_eq!(
        (u.independent_evaluations, u.polish_evaluations),
        (11_000, 2_500)
    );
    assert!(u.independent_feasible && !u.polish_feasible);
    let cot = c.cot.expect("the COT row");
    assert_eq!((cot.pi, cot.best, cot.gain_polish), (0.20, 0.19, 0.05));
    assert_eq!(cot.independent_evaluations, 12_000);
}

#[test]
fn a_check_frame_without_a_row_leaves_it_empty() {
    let f = check_frame();
    let only_u = f.slice(1, 1);
    let c = load_check(&only_u).unwrap();
    assert!(c.u.is_some() && c.cot.is_none());
}

#[test]
fn a_check_frame_missing_a_column_is_an_error_naming_it() {
    let f = check_frame().drop("polish").unwrap();
    let e = load_check(&f).unwrap_err().to_string();
    assert!(e.contains("polish"), "{e}");
}

#[test]
fn cmaes_check_takes_the_check_frames_pi_and_best() {
    let study = Study {
        masses: vec![mass(Some(&check_frame()))],
        ..Default::default()
    };
    let rows = cmaes_check(&study);
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r["m"], 1.0);
    // From `check`, not from `optima` (whose U is 1.6) or Π's front.
    assert_eq!(r["pi_U_max"], 1.50);
    assert_eq!(r["cmaes_U_max"], 1.53);
    assert_eq!(r["pi_COT_min"], 0.20);
    assert_eq!(r["cmaes_COT_min"], 0.19);
}

#[test]
fn cmaes_check_falls_back_to_the_feasible_optima_without_a_check_frame() {
    let study = Study {
        masses: vec![mass(None), MassData::default()],
        ..Default::default()
    };
    let rows = cmaes_check(&study);
    // The mass without any alternatives is left out.
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r["pi_U_max"], 1.5);
    assert_eq!(r["cmaes_U_max"], 1.6);
    assert_eq!(r["pi_COT_min"], 0.2);
    // The COT optimum is infeasible: no CMA-ES value (NaN, written as null).
    assert!(r["cmaes_COT_min"].is_null(), "{r}");
}

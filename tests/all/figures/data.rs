//! The figure stages' data extraction (issue 6) on synthetic artefacts.

use super::*;

use polars_core::prelude::*;
use std::collections::BTreeMap;
use swimopt::figures::empirical::{EmpiricalPoint, Group, PowerLaw, Relations};
use swimopt::figures::fig2::{
    alternative_optima, mass_axis_data, AlternativeOptima, MassAxisInputs, Transition, FIG2_PANELS,
};
use swimopt::figures::stage::{front_table, FrontTable};
use swimopt::pipeline::{Artefacts, InstanceSpec};

/// A `front[m]` table with the given columns (rows by ascending U).
fn front(m: f64, cols: &[(&str, Vec<f64>)]) -> FrontTable {
    let columns: BTreeMap<String, Vec<f64>> = cols
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let u = &columns["U"];
    let cot = &columns["COT"];
    let argmax = (0..u.len()).max_by(|&a, &b| u[a].total_cmp(&u[b]));
    let argmin = (0..cot.len()).min_by(|&a, &b| cot[a].total_cmp(&cot[b]));
    FrontTable {
        m,
        columns,
        u_opt: argmax,
        cot_opt: argmin,
    }
}

fn artefacts(id: &str, kind: &str, m: f64, frames: Vec<(&str, DataFrame)>) -> Artefacts {
    let mut spec = InstanceSpec::new(kind, &[]).value("m", m);
    spec.id = id.to_string();
    Artefacts {
        spec,
        fingerprint: "f".into(),
        frames: frames
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        json: BTreeMap::new(),
    }
}

#[test]
fn front_table_marks_the_flagged_optima() {
    let df = df!(
        "U" => [0.1, 0.2, 0.3],
        "COT" => [0.5, 0.7, 0.9],
        "Re" => [1e4, 2e4, 3e4],
        "u_opt" => [false, false, true],
        "cot_opt" => [true, false, false],
    )
    .unwrap();
    let a = artefacts("front[m=1]", "front", 1.0, vec![("front", df)]);
    let t = front_table(&a, &["Re"]).unwrap();
    assert_eq!(
        (t.m, t.len(), t.u_opt, t.cot_opt),
        (1.0, 3, Some(2), Some(0))
    );
    assert_eq!(t.at("Re", t.u_opt), 3e4);
    assert!(front_table(&a, &["no_such"]).is_err());
}

#[test]
fn mass_axis_series_are_the_band_the_optima_and_the_overlays() {
    // Two masses; U is not monotone in COT's order, so argmax U ≠ last row of COT.
    let fronts = vec![
        front(
            1.0,
            &[
                ("U", vec![0.2, 0.5, 0.4]),
                ("COT", vec![0.3, 0.6, 0.9]),
                ("Re", vec![2e4, 5e4, 4e4]),
                ("T", vec![1.0, 0.5, 0.7]),
                ("hT_total_over_L", vec![0.1, 0.2, 0.15]),
                ("mu_max", vec![0.3, 0.9, 0.5]),
            ],
        ),
        front(
            100.0,
            &[
                ("U", vec![1.0, 2.0]),
                ("COT", vec![0.1, 0.2]),
                ("Re", vec![1e6, 2e6]),
                ("T", vec![2.0, 1.0]),
                ("hT_total_over_L", vec![0.05, f64::NAN]),
                ("mu_max", vec![0.5, 1.0]),
            ],
        ),
    ];
    let alternatives = vec![AlternativeOptima {
        m: 1.0,
        optima: BTreeMap::from([(
            "C_P_M".to_string(),
            BTreeMap::from([("U".to_string(), 0.33)]),
        )]),
    }];
    let empirical = vec![
        EmpiricalPoint {
            group: Group::Fish,
            species: "a".into(),
            source: "s".into(),
            m: 0.5,
            mass_from_length: false,
            quantity: "U",
            value: 0.7,
        },
        EmpiricalPoint {
            group: Group::Cetacean,
            species: "b".into(),
            source: "s".into(),
            m: 200.0,
            mass_from_length: true,
            quantity: "U",
            value: 2.0,
        },
    ];
    let relations = Relations {
        power: vec![PowerLaw {
            quantity: "U".into(),
            variable: "m".into(),
            prefactor: 0.5,
            exponent: 0.27,
            source: "s".into(),
        }],
        frequency: vec![],
    };
    let rt = Transition {
        m_lo: 1.0,
        m_hi: 10.0,
    };
    let d = mass_axis_data(MassAxisInputs {
        panels: &FIG2_PANELS,
        fronts: &fronts,
        alternatives: &alternatives,
        rt_u: Some(rt),
        rt_cot: None,
        empirical: &empirical,
        relations: &relations,
        m_range: [1e-3, 1e6],
        re_cr: Some(5e5),
    })
    .unwrap();
    let panel = |q: &str| d.panels.iter().find(|p| p.quantity == q).unwrap();
    let u = panel("U");
    assert_eq!(u.band, vec![(1.0, 0.2, 0.5), (100.0, 1.0, 2.0)]);
    assert_eq!(u.u_opt, vec![(1.0, 0.5), (100.0, 2.0)], "argmax U");
    assert_eq!(u.cot_opt, vec![(1.0, 0.2), (100.0, 1.0)], "argmin COT");
    assert_eq!(u.cp_m, vec![(1.0, 0.33)]);
    assert!(u.cp_t.is_empty());
    assert_eq!(u.fish, vec![(0.5, 0.7)]);
    assert_eq!(u.cetacean, vec![(200.0, 2.0)]);
    assert_eq!(u.laws.len(), 1);
    for &(m, v) in &u.laws[0].points {
        assert!(
            (v - 0.5 * m.powf(0.27)).abs() <= 1e-12 * v,
            "U law at m = {m}"
        );
    }
    // The T panel follows the other optimum's row: the U-optimal T is that of argmax U.
    assert_eq!(panel("T").u_opt, vec![(1.0, 0.5), (100.0, 1.0)]);
    // NaN is left out of the band.
    assert_eq!(panel("hT_total_over_L").band[1], (100.0, 0.05, 0.05));
    assert_eq!(panel("Re").reference.as_ref().map(|r| r.0), Some(5e5));
    assert!(panel("U").reference.is_none());
    assert_eq!(d.rt_u, Some(rt));
    // A range that is not a range is an error, not a panic.
    let bad = MassAxisInputs {
        panels: &FIG2_PANELS,
        fronts: &fronts,
        alternatives: &[],
        rt_u: None,
        rt_cot: None,
        empirical: &[],
        relations: &relations,
        m_range: [1.0, 1.0],
        re_cr: None,
    };
    assert!(mass_axis_data(bad).is_err());
}

#[test]
fn alternative_optima_are_read_by_objective() {
    let df = df!(
        "objective" => ["C_P_M", "C_P_T"],
        "U" => [0.1, 0.2],
        "COT" => [1.0, 2.0],
    )
    .unwrap();
    let a = artefacts(
        "alternatives[m=1]",
        "alternatives",
        1.0,
        vec![("optima", df)],
    );
    let o = alternative_optima(&a, &["U", "COT"]).unwrap();
    assert_eq!(o.optima["C_P_T"]["COT"], 2.0);
    assert_eq!(o.optima["C_P_M"]["U"], 0.1);
}

#[test]
fn fig3_envelopes_reach_the_tail_amplitude() {
    use swimopt::figures::fig3::fig3_data;
    let f = front(
        1.0,
        &[
            ("U", vec![0.1, 0.2]),
            ("COT", vec![0.5, 0.9]),
            ("hT_param_over_L", vec![0.1, 0.2]),
            ("R0", vec![0.4, 0.3]),
            ("R1", vec![0.45, 0.25]),
        ],
    );
    let d = fig3_data(&[f], &[1.0]).unwrap();
    let (u, c) = (&d[0].u_opt, &d[0].cot_opt);
    // r(L) = ĥ_T (Σ R_n = 1) and r(0) = ĥ_T (1 − 2 R1) (MODEL.md C3).
    assert!((u.last().unwrap().1 - 0.2).abs() < 1e-12);
    assert!((u[0].1 - 0.2 * (1.0 - 0.5)).abs() < 1e-12);
    assert!((c.last().unwrap().1 - 0.1).abs() < 1e-12);
    assert!((c[0].1 - 0.1 * (1.0 - 0.9)).abs() < 1e-12);
    assert!(fig3_data(&[], &[1.0]).is_err());
}

#[test]
fn fig4_picks_shapes_by_rank_and_scales_them_by_the_allometric_length() {
    use swimopt::figures::fig4::{allometric_length, fig4_data};
    let n = 7;
    let lin = |a: f64, b: f64| (0..n).map(|i| a + b * i as f64).collect::<Vec<f64>>();
    let la = allometric_length(10.0);
    let f = front(
        10.0,
        &[
            ("U", lin(0.1, 0.1)),
            ("COT", lin(0.2, 0.05)),
            ("U_norm", lin(0.5, 0.05)),
            ("L", vec![2.0 * la; n]),
            ("D_over_L", vec![0.1; n]),
            ("B_over_L", vec![0.1; n]),
            ("C0", vec![0.0; n]),
            ("C1", vec![0.0; n]),
            ("C2", vec![0.0; n]),
        ],
    );
    let d = fig4_data(&[f], &[10.0], 3).unwrap();
    let rows: Vec<usize> = d[0].shapes.iter().map(|s| s.row).collect();
    assert_eq!(rows, vec![0, 3, 6], "COT-optimal first, U-optimal last");
    let s = &d[0].shapes[2];
    assert!((s.u - 0.7).abs() < 1e-12);
    assert!((s.length_ratio - 2.0).abs() < 1e-12);
    // d(L) = D = 0.1 L, drawn in units of L_a: 0.2 at x = 2 L_a.
    let tail = s.side.last().unwrap();
    assert!((tail.0 - 2.0).abs() < 1e-12 && (tail.1 - 0.2).abs() < 1e-12);
    assert!(s.top.last().unwrap().1.abs() < 1e-3, "b(L) ≈ 0");
}

#[test]
fn fig5_panels_follow_the_species_filter_and_match_observed_speeds() {
    use swimopt::figures::fig5::{fig5_data, Match};
    let m = |o: &str, sp: &str| Match {
        outline: o.into(),
        species: sp.into(),
        s: 0.9,
        m: 1.0,
        m_lo: 0.3,
        m_hi: 3.0,
        u: 0.5,
    };
    let matches = vec![m("a1", "Skipjack tuna"), m("b1", "Atlantic cod")];
    let profiles = vec![
        ("a1".to_string(), 0.0, 0.0, 0.0),
        ("a1".to_string(), 1.0, 0.1, 0.2),
        ("b1".to_string(), 0.5, 0.3, 0.3),
    ];
    let lit = vec![EmpiricalPoint {
        group: Group::Fish,
        species: "skipjack tuna".into(),
        source: "Yuen".into(),
        m: 3.0,
        mass_from_length: true,
        quantity: "U",
        value: 1.4,
    }];
    let all = fig5_data(&matches, &profiles, &[], &lit).unwrap();
    assert_eq!(all.len(), 2);
    assert_eq!(all[0].outline, vec![(0.0, 0.0), (1.0, 0.1)]);
    assert_eq!(all[0].predicted, vec![(0.0, 0.0), (1.0, 0.2)]);
    assert_eq!(all[0].observed_u, vec![(1.4, "Yuen".to_string())]);
    assert!(all[1].observed_u.is_empty());
    let cod = fig5_data(&matches, &profiles, &["Atlantic cod".into()], &lit).unwrap();
    assert_eq!(cod.len(), 1);
    assert_eq!(cod[0].m.outline, "b1");
    assert!(fig5_data(&matches, &profiles, &["whale".into()], &lit).is_err());
}

#[test]
fn s6_finds_the_ends_and_the_non_convexity() {
    use swimopt::figures::figs6::s6_data;
    let convex = front(
        1.0,
        &[("U", vec![1.0, 2.0, 3.0]), ("COT", vec![1.0, 1.2, 2.0])],
    );
    let d = s6_data(&convex).unwrap();
    assert_eq!((d.cot_opt, d.u_opt), (Some((1.0, 1.0)), Some((3.0, 2.0))));
    assert!(!d.non_convex);
    let bulge = front(
        1.0,
        &[("U", vec![1.0, 2.0, 3.0]), ("COT", vec![1.0, 1.8, 2.0])],
    );
    assert!(s6_data(&bulge).unwrap().non_convex);
}

#[test]
fn s8_keeps_each_generations_feasible_non_dominated_members() {
    use swimopt::figures::figs8::{s8_data, Sample};
    let s = |g, u, cot, feasible| Sample {
        generation: g,
        u,
        cot,
        feasible,
    };
    let samples = [
        s(1, 1.0, 1.0, true),
        s(1, 0.5, 2.0, true),  // dominated
        s(1, 2.0, 0.5, false), // infeasible
        s(10, 2.0, 1.5, true),
        s(10, 1.0, 0.8, true),
        s(4, 1.0, 1.0, false),
    ];
    let hv = BTreeMap::from([(1u64, vec![(0.0, 1.0), (10.0, 2.0)])]);
    let d = s8_data(1.0, &samples, hv.clone());
    assert_eq!(d.fronts.keys().copied().collect::<Vec<_>>(), vec![1, 10]);
    assert_eq!(d.fronts[&1], vec![(1.0, 1.0)]);
    assert_eq!(d.fronts[&10], vec![(1.0, 0.8), (2.0, 1.5)]);
    assert_eq!(d.hypervolume, hv);
}

#[test]
fn s9_organisms_are_the_two_optima_of_each_front() {
    use swimopt::figures::figs9::organisms;
    let f = front(
        1.0,
        &[
            ("U", vec![0.1, 0.2]),
            ("COT", vec![0.5, 0.9]),
            ("Re", vec![1e4, 2e4]),
            ("C_f", vec![0.01, 0.009]),
            ("C_D", vec![0.012, 0.011]),
        ],
    );
    let o = organisms(&[f]);
    assert_eq!(o.len(), 2);
    assert_eq!((o[0].optimum, o[0].re, o[0].c_d), (Optimum::U, 2e4, 0.011));
    assert_eq!((o[1].optimum, o[1].re, o[1].c_f), (Optimum::Cot, 1e4, 0.01));
}

//! ESM 6's additional results: the mackerel comparison of ESM 6.1 and the U/L comparison
//! with nature of ESM 6.2.

use super::rules::*;
use super::section4::data_sets;
use super::section4_shape::height_profile;
use super::study::{MassData, Opt, Study};
use super::{Cause, Claim};
use crate::stages::similarity::similarity;
use serde_json::json;

/// The mass of ESM 6.1's comparison \[kg\].
pub const MACKEREL_MASS: f64 = 0.1;

/// ESM 6.1: at m ≈ 0.1 kg the COT-optimal shape is closer to mackerel than the U-optimal one.
pub fn mackerel_cot_optimal(s: &Study) -> Claim {
    let spec = Spec {
        id: "mackerel_cot_optimal",
        section: "ESM 6.1",
        statement: "for m = 0.1kg … Furthermore, COT-optimal shape is somewhat closer to mackerel, while U-optimal is closer to lamprey, figure 4",
    };
    let rule = "at the run's mass nearest to 0.1 kg (within half a decade; else not testable): the shape similarity S of Appendix A(c) of the COT-optimal and the U-optimal organism against each mackerel outline of data/outlines; reproduced if S_COT-opt > S_U-opt for every mackerel outline, partly for some, else not reproduced; the lamprey half is not testable (data/ holds no lamprey outline)";
    let nearest: Option<&MassData> = s
        .nonempty()
        .filter(|d| (d.m / MACKEREL_MASS).log10().abs() <= 0.5)
        .min_by(|a, b| {
            let k = |d: &MassData| (d.m / MACKEREL_MASS).log10().abs();
            k(a).total_cmp(&k(b))
        });
    let mackerel: Vec<_> = s
        .outlines
        .iter()
        .filter(|o| o.species.to_lowercase().contains("mackerel"))
        .collect();
    let rows: Vec<(String, f64, f64)> = match nearest {
        Some(d) => mackerel
            .iter()
            .map(|o| {
                let n = o.height.len() - 1;
                let sv = |opt: Opt| {
                    d.opt(opt)
                        .map_or(f64::NAN, |x| similarity(&height_profile(x, n), &o.height))
                };
                (o.stem.clone(), sv(Opt::Cot), sv(Opt::U))
            })
            .collect(),
        None => Vec::new(),
    };
    let k = rows.iter().filter(|r| r.1 > r.2).count();
    claim(
        spec,
        rule,
        match nearest {
            None => "not testable: no mass of the run within half a decade of 0.1 kg".to_string(),
            Some(d) => format!(
                "at m = {} kg: {}",
                sig(d.m),
                if rows.is_empty() {
                    "no mackerel outline".into()
                } else {
                    join(rows.iter().map(|r| format!("{}: S = {} (COT-optimal) vs {} (U-optimal)", r.0, sig(r.1), sig(r.2))))
                }
            ),
        },
        json!({"m": nearest.map_or(f64::NAN, |d| d.m), "outlines": rows.iter().map(|r| r.0.clone()).collect::<Vec<_>>(),
               "S_cot_opt": rows.iter().map(|r| r.1).collect::<Vec<_>>(), "S_u_opt": rows.iter().map(|r| r.2).collect::<Vec<_>>()}),
        share(k, rows.len(), 1.0, f64::MIN_POSITIVE),
        with_context(
            optima_cause(s, &nearest.map(|d| vec![d.m]).unwrap_or_default()),
            "the U-optimal organism matches the Atlantic mackerel outlines at least as well as the COT-optimal one",
        ),
    )
}

/// (m, value) pairs, ascending m.
type Series = Vec<(f64, f64)>;

/// Π(m)'s band of a quantity, per non-empty mass: (m, min), (m, max).
fn band(s: &Study, q: &str) -> (Series, Series) {
    s.nonempty()
        .map(|d| {
            let (lo, hi) = min_max(&d.front.iter().map(|o| o.get(q)).collect::<Vec<_>>());
            ((d.m, lo), (d.m, hi))
        })
        .unzip()
}

/// Within this many decades of Π's band a measured value "closely" matches.
pub const CLOSE: f64 = 0.301;

/// ESM 6.2, Fig. S12a: the predicted U/L closely matches nature.
pub fn u_over_l_nature(s: &Study) -> Claim {
    let spec = Spec {
        id: "u_over_l_nature",
        section: "ESM 6.2, Fig. S12a",
        statement:
            "The comparison of our predictions for U/L values closely match those found in nature",
    };
    let rule = "the measured relative speeds U/L of data/ with a measured length (per species the geometric means of mass and U/L; the mass from m = 12.62 L^3.11 where not measured): the distance in decades from the value to Π's band of U/L at that mass (log–log interpolation of the band's ends between the run's masses; 0 inside it), species outside the run's mass range left out; \"closely\" when within a factor 2 (log10 2 decades); reproduced if ≥ 75 % of the species are, partly if ≥ 50 %, else not reproduced";
    let (lo, hi) = band(s, "U_over_L");
    let rows: Vec<(String, f64, f64, f64)> = data_sets(s, "U_over_L", false)
        .into_iter()
        .filter_map(|(set, m, v, _)| {
            let (a, b) = (log_interp(&lo, m), log_interp(&hi, m));
            if !(a.is_finite() && b.is_finite()) {
                return None;
            }
            let dist = if v < a {
                (a / v).log10()
            } else if v > b {
                (v / b).log10()
            } else {
                0.0
            };
            Some((set, m, v, dist))
        })
        .collect();
    let close: Vec<bool> = rows.iter().map(|r| r.3 <= CLOSE).collect();
    let far: Vec<String> = rows
        .iter()
        .filter(|r| r.3 > CLOSE)
        .map(|r| {
            format!(
                "{} ({} kg, {} L/s, {} decades off)",
                r.0,
                sig(r.1),
                sig(r.2),
                sig(r.3)
            )
        })
        .collect();
    claim(
        spec,
        rule,
        if rows.is_empty() {
            "no measured U/L inside the run's mass range".to_string()
        } else {
            format!(
                "within a factor 2 of Π's band for {} species; {}",
                count(&close),
                join(rows.iter().map(|r| format!("{}: {} kg, {} L/s, {} decades", r.0, sig(r.1), sig(r.2), sig(r.3))))
            )
        },
        json!({"species": rows.iter().map(|r| r.0.clone()).collect::<Vec<_>>(), "m": rows.iter().map(|r| r.1).collect::<Vec<_>>(),
               "U_over_L": rows.iter().map(|r| r.2).collect::<Vec<_>>(), "decades_from_band": rows.iter().map(|r| r.3).collect::<Vec<_>>()}),
        share(close.iter().filter(|&&c| c).count(), close.len(), PARTLY_FRACTION, 0.5),
        why(
            Cause::Range,
            format!("the measured animals (species and swimming regime of data/, not the paper's Videler data) lie off Π's band: {}", far.join(", ")),
        ),
    )
}

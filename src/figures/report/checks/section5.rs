//! §5's claim about the species comparisons of Fig. 5.

use super::rules::*;
use super::study::{Match, Study};
use super::{Cause, Claim};
use serde_json::json;

/// The position of a best match on its front, t = row/(|Π| − 1) (0 = COT-optimal end).
fn position(m: &Match) -> f64 {
    if m.front_size > 1 {
        m.front_row as f64 / (m.front_size - 1) as f64
    } else {
        0.0
    }
}

/// §5: the tuna-similar organism is close to COT-optimal.
pub fn tuna_cot_optimal(s: &Study) -> Claim {
    let spec = Spec {
        id: "tuna_cot_optimal",
        section: "§5, Fig. 5",
        statement: "the tuna-similar organism being close to COT-optimal — a feat for which tuna is often noted",
    };
    let rule = "not testable unless data/outlines holds a bluefin-tuna outline: the paper's tuna is most likely the giant bluefin tuna (Thunnus thynnus) of its ref. [45] (Wardle et al. 1989, hundreds of kg), matched on kinematics and shape (Fig. 5); for each bluefin outline, the best shape match's position on its front t = row/(|Π| − 1) (0 = COT-optimal end, 1 = U-optimal end; Π sorted by U) would be close to COT-optimal when t ≤ 0.25 (reproduced if for every bluefin outline, partly if for some, else not reproduced); the other tuna outlines' positions are reported for information";
    let front: Vec<&Match> = s.matches.iter().filter(|m| m.front_size > 0).collect();
    let bluefin: Vec<&Match> = front
        .iter()
        .copied()
        .filter(|m| m.species.to_lowercase().contains("bluefin"))
        .collect();
    let tuna: Vec<&Match> = front
        .iter()
        .copied()
        .filter(|m| m.species.to_lowercase().contains("tuna"))
        .collect();
    let k = bluefin.iter().filter(|m| position(m) <= 0.25).count();
    let verdict = share(k, bluefin.len(), 1.0, f64::MIN_POSITIVE);
    let text: Vec<String> = tuna
        .iter()
        .map(|m| {
            format!(
                "{} ({}): S = {}, m = {} kg, row {} of {}, t = {}",
                m.outline,
                m.species,
                sig(m.s),
                sig(m.m),
                m.front_row,
                m.front_size,
                sig(position(m))
            )
        })
        .collect();
    let why_not = if bluefin.is_empty() {
        "not testable: no bluefin-tuna outline with a clear licence could be sourced (data/outlines holds skipjack tuna, 41–47 cm, about 1.8 kg by m = 12.62 L^3.11, shape only, while the paper's tuna is matched on kinematics and shape at a mass of hundreds of kg); for information: "
    } else {
        ""
    };
    claim(
        spec,
        rule,
        format!(
            "{why_not}{}",
            if text.is_empty() {
                "no tuna outline among the similarity matches".to_string()
            } else {
                text.join("; ")
            }
        ),
        json!({"bluefin_outlines": bluefin.iter().map(|m| m.outline.clone()).collect::<Vec<_>>(),
               "tuna_outlines": tuna.iter().map(|m| m.outline.clone()).collect::<Vec<_>>(),
               "position": tuna.iter().map(|m| position(m)).collect::<Vec<_>>()}),
        verdict,
        why(
            Cause::Range,
            "the bluefin outlines' best matches lie away from the COT-optimal end of their fronts",
        ),
    )
}

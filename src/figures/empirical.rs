//! The empirical data the figures overlay (`data/`, sources in `data/SOURCES.md`): measured
//! fish and cetaceans (`swimming_literature_summary.csv`, `catshark_steady_swimming_berio.csv`)
//! and the empirical laws (`empirical_relations.csv`).
//!
//! Every file is a CSV with a header; the loader checks that the columns it reads exist, that
//! numbers parse and are positive (amplitudes/L also ≤ 1) and that `group` is `fish` or
//! `cetacean`. Errors name the file, the line (the header is line 1) and the column.
//!
//! A literature row becomes at most one point per quantity (C20 names: `U`, `COT`, `T`,
//! `hT_total_over_L`, `Re`, `L`, `U_over_L`, `stride_over_L`):
//! * mass: `mass_kg`, else the geometric mean of `mass_kg_min`/`mass_kg_max`, else from the
//!   length by m = 12.62 L^3.11 (then `mass_from_length`); a row without either is not drawn;
//! * every other value: the value, else the geometric mean of its min and max (a bound alone
//!   is not drawn); U also from `speed_L_per_s` × L, T also from 1/`tailbeat_hz`;
//! * h_T/L: halved when `amplitude_definition` says peak-to-peak (the paper's h_T is the
//!   amplitude of the tail's lateral motion);
//! * Re = U L/ν with ν = 10⁻⁶ m²/s, U/L and λ_S/L = U T/L only from a measured L.

use crate::stages::table::{DataError, Table};

/// Project-relative paths of the overlay files.
pub const LITERATURE: &str = "data/swimming_literature_summary.csv";
pub const CATSHARK: &str = "data/catshark_steady_swimming_berio.csv";
pub const RELATIONS: &str = "data/empirical_relations.csv";

/// Kinematic viscosity used for the empirical Re [m²/s] (the model's ν).
pub const NU: f64 = 1e-6;

/// m = 12.62 L^3.11 [kg, m] (Tokić & Yue 2012, Figs. 2/S12 captions).
pub fn mass_from_length(l: f64) -> f64 {
    12.62 * l.powf(3.11)
}

/// Fish or cetacean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Fish,
    Cetacean,
}

/// One measured value of one animal group at one mass.
#[derive(Debug, Clone, PartialEq)]
pub struct EmpiricalPoint {
    pub group: Group,
    pub species: String,
    pub source: String,
    /// Body mass \[kg\].
    pub m: f64,
    /// Whether `m` comes from the length by m = 12.62 L^3.11.
    pub mass_from_length: bool,
    /// C20 name of the quantity.
    pub quantity: &'static str,
    /// Its value (C20 unit).
    pub value: f64,
}

/// A power law `quantity = prefactor · variable^exponent` from `empirical_relations.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerLaw {
    /// Left-hand symbol (`U`, `COT`, `L`, `m`).
    pub quantity: String,
    /// Right-hand variable (`m` or `L`).
    pub variable: String,
    pub prefactor: f64,
    pub exponent: f64,
    pub source: String,
}

/// A tail-beat frequency law `f = a · U/L + b` \[Hz\] from `empirical_relations.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyLaw {
    pub a: f64,
    pub b: f64,
    pub source: String,
    /// The relation as written in the file.
    pub relation: String,
}

/// The laws of `empirical_relations.csv` the figures draw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Relations {
    pub power: Vec<PowerLaw>,
    pub frequency: Vec<FrequencyLaw>,
}

impl Relations {
    /// The power law of `quantity` in `variable`, if the file has one.
    pub fn power_law(&self, quantity: &str, variable: &str) -> Option<&PowerLaw> {
        self.power
            .iter()
            .find(|p| p.quantity == quantity && p.variable == variable)
    }
}

/// The checks of the empirical files' values.
impl Table {
    /// A number that must be positive (and ≤ `max`), or `None` when empty.
    fn number(&self, row: usize, col: &str, max: f64) -> Result<Option<f64>, DataError> {
        let s = self.text(row, col);
        if s.is_empty() {
            return Ok(None);
        }
        let err = |reason: &str| DataError::Value {
            file: self.file.clone(),
            line: self.lines[row],
            column: col.into(),
            value: s.into(),
            reason: reason.into(),
        };
        let v: f64 = s.parse().map_err(|_| err("not a number"))?;
        if !(v.is_finite() && v > 0.0) {
            return Err(err("must be positive and finite"));
        }
        if v > max {
            return Err(err(&format!("must be at most {max}")));
        }
        Ok(Some(v))
    }

    fn group(&self, row: usize) -> Result<Group, DataError> {
        match self.text(row, "group") {
            "fish" => Ok(Group::Fish),
            "cetacean" => Ok(Group::Cetacean),
            other => Err(DataError::Value {
                file: self.file.clone(),
                line: self.lines[row],
                column: "group".into(),
                value: other.into(),
                reason: "must be `fish` or `cetacean`".into(),
            }),
        }
    }
}

/// Columns of `swimming_literature_summary.csv` the loader reads.
pub const LITERATURE_COLUMNS: [&str; 20] = [
    "group",
    "species",
    "mass_kg",
    "mass_kg_min",
    "mass_kg_max",
    "length_m",
    "length_m_min",
    "length_m_max",
    "speed_m_s",
    "speed_m_s_min",
    "speed_m_s_max",
    "speed_L_per_s",
    "tailbeat_hz",
    "period_s",
    "amplitude_over_L",
    "amplitude_over_L_min",
    "amplitude_over_L_max",
    "amplitude_definition",
    "cot_dimensionless",
    "source",
];

/// The value, else the geometric mean of the range (both bounds needed).
fn value_or_range(v: Option<f64>, lo: Option<f64>, hi: Option<f64>) -> Option<f64> {
    v.or(match (lo, hi) {
        (Some(a), Some(b)) => Some((a * b).sqrt()),
        _ => None,
    })
}

/// Parse `swimming_literature_summary.csv` into points (rule in the module docs).
pub fn parse_literature(file: &str, bytes: &[u8]) -> Result<Vec<EmpiricalPoint>, DataError> {
    let csv = Table::parse(file, bytes, &LITERATURE_COLUMNS)?;
    let mut out = Vec::new();
    for r in 0..csv.rows.len() {
        let num = |c: &str| csv.number(r, c, f64::INFINITY);
        let amp = |c: &str| csv.number(r, c, 1.0);
        let group = csv.group(r)?;
        let length = value_or_range(num("length_m")?, num("length_m_min")?, num("length_m_max")?);
        let mass = value_or_range(num("mass_kg")?, num("mass_kg_min")?, num("mass_kg_max")?);
        let speed_l = num("speed_L_per_s")?;
        let speed = value_or_range(
            num("speed_m_s")?,
            num("speed_m_s_min")?,
            num("speed_m_s_max")?,
        )
        .or_else(|| Some(speed_l? * length?));
        let period = num("period_s")?.or(num("tailbeat_hz")?.map(|f| 1.0 / f));
        let mut amplitude = value_or_range(
            amp("amplitude_over_L")?,
            amp("amplitude_over_L_min")?,
            amp("amplitude_over_L_max")?,
        );
        if csv.text(r, "amplitude_definition").contains("peak-to-peak") {
            amplitude = amplitude.map(|a| a / 2.0);
        }
        let cot = num("cot_dimensionless")?;
        let (m, from_length) = match (mass, length) {
            (Some(m), _) => (m, false),
            (None, Some(l)) => (mass_from_length(l), true),
            (None, None) => continue,
        };
        let mut push = |quantity: &'static str, value: Option<f64>| {
            if let Some(value) = value {
                out.push(EmpiricalPoint {
                    group,
                    species: csv.text(r, "species").to_string(),
                    source: csv.text(r, "source").to_string(),
                    m,
                    mass_from_length: from_length,
                    quantity,
                    value,
                });
            }
        };
        push("U", speed);
        push("COT", cot);
        push("T", period);
        push("hT_total_over_L", amplitude);
        push("L", length);
        push("Re", speed.zip(length).map(|(u, l)| u * l / NU));
        push("U_over_L", speed.zip(length).map(|(u, l)| u / l));
        push(
            "stride_over_L",
            speed.zip(period).zip(length).map(|((u, t), l)| u * t / l),
        );
    }
    Ok(out)
}

/// Columns of `catshark_steady_swimming_berio.csv` the loader reads.
pub const CATSHARK_COLUMNS: [&str; 8] = [
    "group",
    "species",
    "total_length_m",
    "speed_m_s",
    "period_s",
    "tail_amplitude_over_L",
    "Re",
    "mass_kg_allometric",
];

/// Parse the catshark kinematics: one point per row and quantity (mass from the length).
pub fn parse_catshark(file: &str, bytes: &[u8]) -> Result<Vec<EmpiricalPoint>, DataError> {
    let csv = Table::parse(file, bytes, &CATSHARK_COLUMNS)?;
    let mut out = Vec::new();
    for r in 0..csv.rows.len() {
        let num = |c: &str| csv.number(r, c, f64::INFINITY);
        let group = csv.group(r)?;
        let Some(m) = num("mass_kg_allometric")? else {
            continue;
        };
        let l = num("total_length_m")?;
        let u = num("speed_m_s")?;
        let t = num("period_s")?;
        let values = [
            ("U", u),
            ("T", t),
            (
                "hT_total_over_L",
                csv.number(r, "tail_amplitude_over_L", 1.0)?,
            ),
            ("Re", num("Re")?),
            ("L", l),
            ("U_over_L", u.zip(l).map(|(u, l)| u / l)),
            (
                "stride_over_L",
                u.zip(t).zip(l).map(|((u, t), l)| u * t / l),
            ),
        ];
        for (quantity, value) in values {
            if let Some(value) = value {
                out.push(EmpiricalPoint {
                    group,
                    species: csv.text(r, "species").to_string(),
                    source: "Berio, Morerod & Di Santo (catshark steady swimming)".into(),
                    m,
                    mass_from_length: true,
                    quantity,
                    value,
                });
            }
        }
    }
    Ok(out)
}

/// Bainbridge 1958, `V = (1/4) L (3 f − 4)` (V in cm/s, L in cm): f = (4/3) U/L + 4/3.
const BAINBRIDGE: &str = "V = (1/4) * L * (3 f - 4)";

/// Parse `empirical_relations.csv`: power laws `Y = a * X^b` (X = m or L, numeric a > 0 and b)
/// and frequency laws `f = a * (U/L) + b` and Bainbridge's; other relations are skipped (stated
/// as exponents only, or with per-species coefficients).
pub fn parse_relations(file: &str, bytes: &[u8]) -> Result<Relations, DataError> {
    let csv = Table::parse(
        file,
        bytes,
        &["source", "quantity", "relation", "units", "validity"],
    )?;
    let mut rel = Relations::default();
    for r in 0..csv.rows.len() {
        let text = csv.text(r, "relation");
        let source = csv.text(r, "source").to_string();
        let bad = |reason: &str| DataError::Value {
            file: csv.file.clone(),
            line: r + 2,
            column: "relation".into(),
            value: text.into(),
            reason: reason.into(),
        };
        let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        if text == BAINBRIDGE {
            rel.frequency.push(FrequencyLaw {
                a: 4.0 / 3.0,
                b: 4.0 / 3.0,
                source,
                relation: text.into(),
            });
            continue;
        }
        // Relations stated as proportionalities only have no ` = `: not drawn.
        let Some((lhs, rhs)) = text.split_once(" = ") else {
            continue;
        };
        if lhs.trim() == "f" {
            // f = a * (U/L) + b
            if let Some((a, b)) = rhs.split_once("* (U/L) +") {
                let (Some(a), Some(b)) = (num(a), num(b)) else {
                    return Err(bad("frequency law coefficients are not numbers"));
                };
                rel.frequency.push(FrequencyLaw {
                    a,
                    b,
                    source,
                    relation: text.into(),
                });
            }
            continue;
        }
        // Y = a * X^b with numeric a, b (symbolic coefficients, e.g. per-species tables, are
        // not drawn).
        let Some((a, power)) = rhs.split_once('*') else {
            continue;
        };
        let Some((x, b)) = power.trim().split_once('^') else {
            continue;
        };
        let x = x.trim();
        if !(x == "m" || x == "L") || lhs.trim().contains(' ') {
            continue;
        }
        let (Some(a), Some(b)) = (num(a), num(b)) else {
            continue;
        };
        if a <= 0.0 {
            return Err(bad("power law prefactor must be positive"));
        }
        rel.power.push(PowerLaw {
            quantity: lhs.trim().to_string(),
            variable: x.to_string(),
            prefactor: a,
            exponent: b,
            source,
        });
    }
    Ok(rel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_files_load() {
        let root = env!("CARGO_MANIFEST_DIR");
        let read = |p: &str| std::fs::read(format!("{root}/{p}")).unwrap();
        let lit = parse_literature(LITERATURE, &read(LITERATURE)).unwrap();
        assert!(lit.iter().any(|p| p.group == Group::Cetacean));
        assert!(lit.iter().any(|p| p.quantity == "COT"));
        let cat = parse_catshark(CATSHARK, &read(CATSHARK)).unwrap();
        assert_eq!(cat.iter().filter(|p| p.quantity == "U").count(), 51);
        let rel = parse_relations(RELATIONS, &read(RELATIONS)).unwrap();
        let u = rel.power_law("U", "m").unwrap();
        assert_eq!((u.prefactor, u.exponent), (0.50, 0.27));
        assert_eq!(rel.power_law("m", "L").unwrap().exponent, 3.11);
        assert_eq!(rel.power_law("COT", "m").unwrap().exponent, -0.24);
        assert_eq!(rel.frequency.len(), 2);
    }

    #[test]
    fn rows_become_points_by_the_documented_rule() {
        let mut header = LITERATURE_COLUMNS.join(",");
        header.push('\n');
        // mass range, speed range, peak-to-peak amplitude, no length.
        let row = "fish,a,,1,4,,,,,2,8,,,,0.2,,,peak-to-peak,0.3,src\n";
        let pts = parse_literature("x.csv", format!("{header}{row}").as_bytes()).unwrap();
        let get = |q: &str| pts.iter().find(|p| p.quantity == q).map(|p| (p.m, p.value));
        assert_eq!(get("U"), Some((2.0, 4.0)));
        assert_eq!(get("hT_total_over_L"), Some((2.0, 0.1)));
        assert_eq!(get("COT"), Some((2.0, 0.3)));
        assert_eq!(get("Re"), None, "no measured length");
        // Length only: the mass comes from m = 12.62 L^3.11; U from U/L · L.
        let row = "cetacean,b,,,,2,,,,,,1.5,,,,,,,,src\n";
        let pts = parse_literature("x.csv", format!("{header}{row}").as_bytes()).unwrap();
        let u = pts.iter().find(|p| p.quantity == "U").unwrap();
        assert!(u.mass_from_length && (u.m - 12.62 * 2f64.powf(3.11)).abs() < 1e-9);
        assert_eq!((u.value, u.group), (3.0, Group::Cetacean));
        assert_eq!(
            pts.iter().find(|p| p.quantity == "Re").unwrap().value,
            6.0e6
        );
        // Neither mass nor length: nothing.
        let row = "fish,c,,,,,,,1,,,,,,,,,,,src\n";
        assert!(
            parse_literature("x.csv", format!("{header}{row}").as_bytes())
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let mut header = LITERATURE_COLUMNS.join(",");
        header.push('\n');
        let row = "fish,a,-1,,,,,,,,,,,,,,,,,src\n";
        let e = parse_literature("lit.csv", format!("{header}{row}").as_bytes()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "lit.csv: line 2: column `mass_kg`: must be positive and finite (got `-1`)"
        );
        let row = "bird,a,1,,,,,,,,,,,,,,,,,src\n";
        let e = parse_literature("lit.csv", format!("{header}{row}").as_bytes()).unwrap_err();
        assert!(e.to_string().contains("line 2: column `group`"), "{e}");
        let row = "fish,a,1,,,,,,,,,,,,1.5,,,,,src\n";
        let e = parse_literature("lit.csv", format!("{header}{row}").as_bytes()).unwrap_err();
        assert!(
            e.to_string()
                .contains("`amplitude_over_L`: must be at most 1"),
            "{e}"
        );
        let renamed = header.replace("speed_m_s,", "speed_cm_s,");
        let e = parse_literature("lit.csv", renamed.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("missing column `speed_m_s`"), "{e}");
        let e = parse_relations(
            "rel.csv",
            b"source,quantity,relation,units,validity\ns,q,U = -0.5 * m^0.2,u,v\n",
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("rel.csv: line 2: column `relation`"),
            "{e}"
        );
    }
}

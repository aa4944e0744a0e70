//! The loader of the body outlines in `data/outlines/` (sources and licences:
//! `data/SOURCES.md`). A file is a CSV with a header; the columns read are `species`,
//! `scientific_name`, `x_over_L` (axial position in body lengths, from 0 at the nose to 1,
//! strictly increasing), `height_over_L` (dorso-ventral height in body lengths, ≥ 0) and,
//! where present, `specimen_length_m` (the specimen's length in metres, > 0, the same on every
//! row). Column names carry the unit; a file with e.g. `height_m` instead of `height_over_L` is
//! rejected. Every error names the file, the line (1-based, the header is line 1) and the
//! column.

pub use crate::config::schema::OUTLINES;

/// The project-relative path of an outline file.
pub fn outline_path(stem: &str) -> String {
    format!("data/outlines/{stem}.csv")
}

pub use super::table::DataError;
use super::table::Table;

/// One specimen's outline.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// File stem.
    pub stem: String,
    pub species: String,
    pub scientific_name: String,
    /// Specimen length \[m\], if the file gives it.
    pub length_m: Option<f64>,
    /// Axial positions x/L, strictly increasing from 0 to 1.
    pub x: Vec<f64>,
    /// Heights d/L.
    pub height: Vec<f64>,
}

impl Outline {
    /// Height d/L at `x` (linear interpolation; 0 outside [0, 1]).
    pub fn height_at(&self, x: f64) -> f64 {
        if x < self.x[0] || x > *self.x.last().unwrap() {
            return 0.0;
        }
        let k = self.x.partition_point(|&v| v < x);
        if k == 0 {
            return self.height[0];
        }
        let (x0, x1) = (self.x[k - 1], self.x[k]);
        let t = (x - x0) / (x1 - x0);
        self.height[k - 1] + t * (self.height[k] - self.height[k - 1])
    }
}

/// Parses and validates an outline file (`file` is the name used in errors).
pub fn parse_outline(file: &str, stem: &str, bytes: &[u8]) -> Result<Outline, DataError> {
    let t = Table::parse(file, bytes, &[])?;
    let c_species = t.column("species", "")?;
    let c_sci = t.column("scientific_name", "")?;
    let c_x = t.column("x_over_L", " (axial position in body lengths)")?;
    let c_h = t.column("height_over_L", " (height in body lengths)")?;
    let c_len = t.header.iter().position(|h| h == "specimen_length_m");
    let mut o = Outline {
        stem: stem.into(),
        species: String::new(),
        scientific_name: String::new(),
        length_m: None,
        x: Vec::new(),
        height: Vec::new(),
    };
    for (r, f) in t.rows.iter().enumerate() {
        let bad = |c: usize, reason: &str| t.bad(r, c, reason);
        let num = |c: usize| -> Result<f64, DataError> {
            f[c].trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(c, "not a finite number"))
        };
        let x = num(c_x)?;
        let h = num(c_h)?;
        if !(0.0..=1.0).contains(&x) {
            return Err(bad(c_x, "x/L must lie in [0, 1]"));
        }
        if o.x.last().is_some_and(|&p| x <= p) {
            return Err(bad(c_x, "x/L must increase strictly"));
        }
        if h < 0.0 {
            return Err(bad(c_h, "height/L must be ≥ 0"));
        }
        if h > 1.0 {
            return Err(bad(c_h, "height/L above 1: not in body lengths?"));
        }
        if let Some(c) = c_len {
            let l = num(c)?;
            if l <= 0.0 {
                return Err(bad(c, "length must be positive [m]"));
            }
            if o.length_m.is_some_and(|p| p != l) {
                return Err(bad(c, "length differs from earlier rows"));
            }
            o.length_m = Some(l);
        }
        if o.x.is_empty() {
            o.species = f[c_species].trim().to_string();
            o.scientific_name = f[c_sci].trim().to_string();
        }
        o.x.push(x);
        o.height.push(h);
    }
    if o.x.len() < 2 || o.x[0] != 0.0 || *o.x.last().unwrap() != 1.0 {
        return Err(DataError::File {
            file: file.into(),
            reason: "x_over_L must run from 0 to 1 with at least two rows".into(),
        });
    }
    if !o.height.iter().any(|&h| h > 0.0) {
        return Err(DataError::File {
            file: file.into(),
            reason: "height_over_L is zero everywhere".into(),
        });
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "species,scientific_name,x_over_L,height_over_L,specimen_length_m\n\
                        Cod,\"Gadus, morhua\",0,0,0.39\nCod,\"Gadus, morhua\",0.5,0.2,0.39\n\
                        Cod,\"Gadus, morhua\",1,0,0.39\n";

    #[test]
    fn a_good_file_parses_and_interpolates() {
        let o = parse_outline("cod.csv", "cod", GOOD.as_bytes()).unwrap();
        assert_eq!(o.scientific_name, "Gadus, morhua");
        assert_eq!(o.length_m, Some(0.39));
        assert!((o.height_at(0.25) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = parse_outline(
            "cod.csv",
            "cod",
            GOOD.replace("0.5,0.2", "0.5,abc").as_bytes(),
        )
        .unwrap_err()
        .to_string();
        assert_eq!(
            e,
            "cod.csv: line 3: column `height_over_L`: not a finite number (got `abc`)"
        );
        let e = parse_outline(
            "cod.csv",
            "cod",
            GOOD.replace("height_over_L", "height_m").as_bytes(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("line 1: missing column `height_over_L`"), "{e}");
        let e = parse_outline(
            "cod.csv",
            "cod",
            GOOD.replace("\nCod,\"Gadus, morhua\",1,", "\nCod,\"Gadus, morhua\",0.4,")
                .as_bytes(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("line 4: column `x_over_L`: x/L must increase strictly"),
            "{e}"
        );
    }

    #[test]
    fn the_shipped_outlines_are_valid() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        for stem in OUTLINES {
            let rel = outline_path(stem);
            let bytes = std::fs::read(root.join(&rel)).unwrap();
            let o = parse_outline(&rel, stem, &bytes).unwrap_or_else(|e| panic!("{e}"));
            assert!(o.x.len() > 100, "{stem}");
        }
    }
}

//! Time `muscle::sample_station_columns` alone on 127 random stations:
//! `profile_muscle [REPS=20000] [single|double]`.
use nalgebra::Complex;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swimopt::model::muscle::{
    sample_station_columns, HillConstants, PhaseTable, Precision, SampleScratch, Station,
    StationResults,
};

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20000);
    let precision = match std::env::args().nth(2).as_deref() {
        None | Some("single") => Precision::Single,
        Some("double") => Precision::Double,
        Some(other) => {
            eprintln!("profile_muscle: precision must be `single` or `double`, not `{other}`");
            std::process::exit(2);
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(2012);
    let mut next = || rng.random_range(-1.0..1.0);
    let hc = HillConstants {
        f0: 150e3,
        v_max: 5.0,
        g: 4.0,
    };
    let stations: Vec<Station> = (0..127)
        .map(|_| Station {
            moment: Complex::new(next(), next()),
            curvature_rate: Complex::new(3.0 * next(), 3.0 * next()),
            half_width: 0.5 + 0.4 * next(),
            muscle_area: 1e-4,
        })
        .collect();
    let phases = PhaseTable::new(64);
    let mut scratch = SampleScratch::default();
    let n = stations.len();
    let mut columns = vec![vec![0.0; n]; 5];
    let mut acc = 0.0;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        let [mu_max, p_musc, p_mech, vr_max, efficiency] = &mut columns[..] else {
            unreachable!("five columns")
        };
        let out = StationResults {
            mu_max,
            p_musc,
            p_mech,
            vr_max,
            efficiency,
        };
        sample_station_columns(&stations, &hc, &phases, precision, &mut scratch, out);
        acc += columns[0]
            .iter()
            .zip(&columns[1])
            .map(|(m, p)| m + p)
            .sum::<f64>();
    }
    let per = t.elapsed().as_secs_f64() / reps as f64;
    println!("{acc} {:.3} us/call", per * 1e6);
}

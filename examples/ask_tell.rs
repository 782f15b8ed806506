//! Drive the paper's GA by hand: ask for candidates, score them with your own function, tell.
//!
//! `cargo run --release --example ask_tell`
//!
//! The optimizer only steps; whoever calls it owns the loop (here a closure stands in for an
//! RL run). Scores go back in ask order, so the same seed gives the same search.

use std::sync::Arc;

use gadrl::core::{Encoding, Optimizer};
use gadrl::ga::{paper6, BinaryEncoding, Decoding, Ga, GaConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The six hyperparameters of the paper, 11 bits each, decoded the paper's way.
    let encoding: Arc<dyn Encoding> = Arc::new(BinaryEncoding::new(paper6(), Decoding::Binary)?);
    let mut ga = Ga::new(GaConfig::default(), encoding, 7);

    // A stand-in for "epochs until success ≥ 0.85": best near polyak 0.95, gamma 0.98.
    let epochs =
        |polyak: f64, gamma: f64| 5.0 + 40.0 * ((polyak - 0.95).powi(2) + (gamma - 0.98).powi(2));

    let mut asked = 0;
    while !ga.is_finished() {
        let batch = ga.ask()?;
        asked += batch.len();
        let fitness: Vec<f64> = batch
            .iter()
            .map(|c| {
                let hp = &c.hyperparams;
                let (p, g) = (
                    hp.get_f64("polyak").unwrap_or(0.0),
                    hp.get_f64("gamma").unwrap_or(0.0),
                );
                1.0 / epochs(p, g)
            })
            .collect();
        ga.tell(&fitness)?;
    }

    let best = ga
        .best()
        .ok_or("the GA finished without a scored candidate")?;
    println!("{asked} candidates asked; best fitness {:.4}", best.fitness);
    for (key, value) in best.hyperparams.iter() {
        println!("  {key} = {value}");
    }
    Ok(())
}

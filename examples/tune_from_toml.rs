//! Run a whole tune from a TOML string through the library — what `gadrl tune` does.
//!
//! `cargo run --release --example tune_from_toml`
//!
//! The config is validated once (`build`), then the `Tuner` drives the GA over the `sphere`
//! objective and writes evaluations.jsonl, state.json and best.json as it goes.

use gadrl::core::TuneRecorder;
use gadrl::input::parse_toml;
use gadrl::tune_file::TuneFile;

const CONFIG: &str = r#"
[tune]
name = "example-sphere"
seed = 3
optimizer = { type = "ga", population = 20, generations = 20 }
space = [
  { key = "polyak", low = 0.5, high = 1.0 },
  { key = "actor_lr", low = 1e-5, high = 1e-2, scale = "log" },
]

[objective]
type = "sphere"
target = { polyak = 0.95, actor_lr = 0.001 }
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file: TuneFile = parse_toml(CONFIG, "the example's config")?;
    let mut tuner = file.build()?.tuner;

    let dir = std::env::temp_dir().join("gadrl-example-sphere");
    let _ = std::fs::remove_dir_all(&dir);
    let mut recorder = TuneRecorder::create(&dir)?;
    let summary = tuner.run(
        &mut recorder,
        None,
        &mut (),
        &gadrl::core::CancelFlag::new(),
    )?;

    let best = summary.best.as_ref().ok_or("no candidate succeeded")?;
    println!(
        "{} evaluations; best fitness {:.5}",
        summary.cost.evaluations, best.fitness
    );
    for (key, value) in best.hyperparams.iter() {
        println!("  {key} = {value}");
    }
    println!("records in {}", dir.display());
    Ok(())
}

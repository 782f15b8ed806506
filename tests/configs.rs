//! Every config shipped in `configs/` parses and builds (validated once, as `gadrl tune` and
//! `gadrl run` do): tune files and experiment files alike; the MuJoCo ones need the `mujoco`
//! feature.

use std::path::Path;

use gadrl::input::parse_toml;
use gadrl::study::{ExperimentFile, StudyPlan};
use gadrl::tune_file::TuneFile;

#[test]
fn every_shipped_config_builds() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let (mut tunes, mut studies) = (0, 0);
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.contains("mujoco") && !cfg!(feature = "mujoco") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        if text.lines().any(|l| l.trim() == "[experiment]") {
            let file: ExperimentFile =
                parse_toml(&text, &name).unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
            if let Err(e) = StudyPlan::build(&file) {
                panic!("{name} does not build: {e}");
            }
            studies += 1;
        } else {
            let file: TuneFile =
                parse_toml(&text, &name).unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
            if let Err(e) = file.build() {
                panic!("{name} does not build: {e}");
            }
            tunes += 1;
        }
    }
    assert!(tunes >= 4, "only {tunes} tune configs in {}", dir.display());
    assert!(
        studies >= 2,
        "only {studies} experiment configs in {}",
        dir.display()
    );
}

//! Every tune file shipped in `configs/` parses and builds (validated once, as `gadrl tune`
//! does); the MuJoCo ones need the `mujoco` feature.

use std::path::Path;

use gadrl::input::parse_toml;
use gadrl::tune_file::TuneFile;

#[test]
fn every_shipped_config_builds() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut built = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.starts_with("mujoco-") && !cfg!(feature = "mujoco") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let file: TuneFile =
            parse_toml(&text, &name).unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
        if let Err(e) = file.build() {
            panic!("{name} does not build: {e}");
        }
        built += 1;
    }
    assert!(
        built >= 4,
        "only {built} configs found in {}",
        dir.display()
    );
}

//! `gadrl report` on a committed study directory writes the bytes committed beside it: the
//! report's text files (report.md, the CSVs, the SVGs) equal, the PNGs by their SHA-256.
//!
//! The study in `tests/fixtures/report-golden/study` is a real run of
//! `tests/fixtures/tiny-study.toml`; `expected/` is what `gadrl report` wrote on it. A change
//! that means to change the report regenerates `expected/` with `GADRL_BLESS=1` (and says so
//! in its commit); any other change must leave every byte as it is.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gadrl::report::write_report;
use sha2::{Digest, Sha256};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/report-golden")
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `png.sha256` as `sha256sum` writes it: digest, two spaces, file name.
fn read_digests(path: &Path) -> BTreeMap<String, String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let (digest, name) = l.split_once("  ").expect("`<digest>  <name>` lines");
            (name.to_string(), digest.to_string())
        })
        .collect()
}

#[test]
fn the_report_of_a_committed_study_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("study");
    common::copy_dir(&fixture().join("study"), &study);
    let summary = write_report(&study).unwrap();
    let report = summary.markdown.parent().unwrap().to_path_buf();

    let mut written: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    for entry in std::fs::read_dir(&report).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        written.insert(name, std::fs::read(entry.path()).unwrap());
    }
    let expected_dir = fixture().join("expected");
    if std::env::var_os("GADRL_BLESS").is_some() {
        std::fs::remove_dir_all(&expected_dir).unwrap();
        std::fs::create_dir_all(&expected_dir).unwrap();
        let mut digests = String::new();
        for (name, bytes) in &written {
            if name.ends_with(".png") {
                digests.push_str(&format!("{}  {name}\n", sha256_hex(bytes)));
            } else {
                std::fs::write(expected_dir.join(name), bytes).unwrap();
            }
        }
        std::fs::write(expected_dir.join("png.sha256"), digests).unwrap();
        return;
    }

    let digests = read_digests(&expected_dir.join("png.sha256"));
    let mut expected_names: Vec<String> = digests.keys().cloned().collect();
    for entry in std::fs::read_dir(&expected_dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name != "png.sha256" {
            expected_names.push(name);
        }
    }
    expected_names.sort();
    let written_names: Vec<String> = written.keys().cloned().collect();
    assert_eq!(written_names, expected_names, "the report's files");

    for (name, bytes) in &written {
        if let Some(digest) = digests.get(name) {
            assert_eq!(&sha256_hex(bytes), digest, "{name} differs from its digest");
        } else {
            let want = std::fs::read(expected_dir.join(name)).unwrap();
            if bytes != &want {
                let got = String::from_utf8_lossy(bytes);
                let want = String::from_utf8_lossy(&want);
                let line = got
                    .lines()
                    .zip(want.lines())
                    .position(|(a, b)| a != b)
                    .map_or(got.lines().count().min(want.lines().count()), |i| i);
                panic!(
                    "{name} differs from the committed file at line {}:\n  got:  {:?}\n  want: {:?}",
                    line + 1,
                    got.lines().nth(line),
                    want.lines().nth(line)
                );
            }
        }
    }
}

/// The published MuJoCo study (`docs/results/paper-laptop-mujoco`, its study's files and its
/// report) is re-reported to the same bytes: a change to the report regenerates the
/// published report with `gadrl report docs/results/paper-laptop-mujoco` in the same commit.
#[test]
fn the_published_mujoco_study_reports_to_its_committed_report() {
    re_reports_to_its_committed_report("docs/results/paper-laptop-mujoco");
}

/// The published FetchPush study likewise (`gadrl report docs/results/paper-laptop-push`).
#[test]
fn the_published_push_study_reports_to_its_committed_report() {
    re_reports_to_its_committed_report("docs/results/paper-laptop-push");
}

/// The republished tuned rows of the laptop study likewise (`gadrl report
/// docs/results/paper-laptop-tuned`).
#[test]
fn the_published_tuned_laptop_study_reports_to_its_committed_report() {
    re_reports_to_its_committed_report("docs/results/paper-laptop-tuned");
}

/// `gadrl report` on a copy of the published study `dir` (without its report) writes the
/// committed report's files, byte for byte.
fn re_reports_to_its_committed_report(published_dir: &str) {
    let published = Path::new(env!("CARGO_MANIFEST_DIR")).join(published_dir);
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("study");
    common::copy_dir(&published, &study);
    std::fs::remove_dir_all(study.join("report")).unwrap();
    write_report(&study).unwrap();
    let committed = published.join("report");
    let mut names: Vec<String> = std::fs::read_dir(&committed)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut written: Vec<String> = std::fs::read_dir(study.join("report"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    assert_eq!(written, names, "the report's files");
    for name in names {
        let want = std::fs::read(committed.join(&name)).unwrap();
        let got = std::fs::read(study.join("report").join(&name)).unwrap();
        assert!(
            got == want,
            "{name} differs from the published one: run `gadrl report {published_dir}`"
        );
    }
}

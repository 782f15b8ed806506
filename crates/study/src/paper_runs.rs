//! The per-run values behind the paper's Tables 5–8, from the authors' spreadsheet
//! (`Experiments/Gym env analysis.xlsx` of <https://github.com/aralab-unr/ga-drl-aubo-ara-lab>),
//! shipped as `data/sehgal2022-runs.toml` (written by `scripts/authors-runs.py`) and embedded
//! here.
//!
//! Each of the 120 cells of Tables 5–8 ([`crate::paper`]) is the mean of 10 runs; this module
//! gives those runs, in the spreadsheet's order and the paper's units (a run that never
//! reached the target at the cap, as the tables entered it). Their mean is the printed cell,
//! to its digits, except two cells that `data/sehgal2022.toml` lists as inconsistent (PPO's
//! running time on DoorOpening and FetchSlide); the tests check both.
//!
//! ```
//! use gadrl_study::paper::{PaperMethod, PaperTable, PaperTask};
//! use gadrl_study::paper_runs::runs;
//! let push = runs(PaperTable::Epochs, PaperMethod::GaDdpgHer, PaperTask::FetchPush).unwrap();
//! assert_eq!(push.len(), 10);
//! assert!((push.iter().sum::<f64>() / 10.0 - 12.6).abs() < 1e-9);
//! ```

use std::sync::OnceLock;

use serde::Deserialize;

use crate::paper::{ByMethod, ByTask, PaperMethod, PaperTable, PaperTask};

/// Where the data file lies in the repository.
pub const PAPER_RUNS_PATH: &str = "data/sehgal2022-runs.toml";

/// The data file's text, embedded at build time.
pub const PAPER_RUNS_TOML: &str = include_str!("../../../data/sehgal2022-runs.toml");

/// The `schema_version` this module reads.
pub const SCHEMA_VERSION: u32 = 1;

/// Why the per-run data could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PaperRunsError {
    /// The text is not TOML of the expected shape (a missing, unknown or mistyped field).
    #[error("paper runs: {0}")]
    Parse(#[from] toml::de::Error),
    /// The file is of another schema version.
    #[error("paper runs: schema_version {found}, this build reads {expected}")]
    SchemaVersion {
        /// The file's version.
        found: u32,
        /// The version this module reads ([`SCHEMA_VERSION`]).
        expected: u32,
    },
    /// The file parses but a list is not what it must be.
    #[error("paper runs: {0}")]
    Invalid(String),
}

/// The whole data file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperRuns {
    /// The file's schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// Where the values were read.
    pub source: RunsSource,
    /// Per table, method and task: the runs.
    pub runs: ByTable<ByMethod<ByTask<RunList>>>,
}

/// The spreadsheet the values were read from.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunsSource {
    /// The authors' repository.
    pub repository: String,
    /// The workbook's path in it.
    pub path: String,
    /// Its sheet.
    pub sheet: String,
    /// The commit read.
    pub commit: String,
    /// Runs per list.
    pub runs: usize,
}

/// A value per table of Tables 5–8.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ByTable<T> {
    /// Table 5's.
    pub episodes: T,
    /// Table 6's.
    pub running_time: T,
    /// Table 7's.
    pub steps: T,
    /// Table 8's.
    pub epochs: T,
}

impl<T> ByTable<T> {
    /// The value of `table`.
    pub fn get(&self, table: PaperTable) -> &T {
        match table {
            PaperTable::Episodes => &self.episodes,
            PaperTable::RunningTime => &self.running_time,
            PaperTable::Steps => &self.steps,
            PaperTable::Epochs => &self.epochs,
        }
    }
}

/// One cell's runs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunList {
    /// The spreadsheet cells they were read from (`B50:B59`).
    pub cells: String,
    /// The runs' values, in the spreadsheet's order, in the table's unit.
    pub values: Vec<f64>,
}

/// Parses the embedded data file ([`PAPER_RUNS_TOML`], `data/sehgal2022-runs.toml`).
pub fn sehgal2022_runs() -> Result<PaperRuns, PaperRunsError> {
    parse(PAPER_RUNS_TOML)
}

/// Parses `text` in the data file's format and checks every list: `source.runs` finite
/// values ≥ 0.
pub fn parse(text: &str) -> Result<PaperRuns, PaperRunsError> {
    let data: PaperRuns = toml::from_str(text)?;
    if data.schema_version != SCHEMA_VERSION {
        return Err(PaperRunsError::SchemaVersion {
            found: data.schema_version,
            expected: SCHEMA_VERSION,
        });
    }
    for table in PaperTable::ALL {
        for method in PaperMethod::ALL {
            for task in PaperTask::ALL {
                let list = data.list(table, method, task);
                let what = || format!("runs.{}.{}.{}", table.key(), method.key(), task.key());
                if list.values.len() != data.source.runs {
                    return Err(PaperRunsError::Invalid(format!(
                        "{} holds {} values, not {}",
                        what(),
                        list.values.len(),
                        data.source.runs
                    )));
                }
                if let Some(v) = list.values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                    return Err(PaperRunsError::Invalid(format!(
                        "{} holds {v}: not a finite value ≥ 0",
                        what()
                    )));
                }
            }
        }
    }
    Ok(data)
}

impl PaperRuns {
    /// The list of (`table`, `method`, `task`), with the cells it was read from.
    pub fn list(&self, table: PaperTable, method: PaperMethod, task: PaperTask) -> &RunList {
        self.runs.get(table).get(method).get(task)
    }

    /// The runs the cell (`table`, `method`, `task`) averages.
    pub fn runs(&self, table: PaperTable, method: PaperMethod, task: PaperTask) -> Option<&[f64]> {
        Some(self.list(table, method, task).values.as_slice())
    }
}

/// The runs the cell (`table`, `method`, `task`) of the embedded data averages; `None` where
/// the file holds none (it holds every cell's: `None` only if it failed to parse, which this
/// module's tests rule out).
pub fn runs(table: PaperTable, method: PaperMethod, task: PaperTask) -> Option<&'static [f64]> {
    static DATA: OnceLock<Option<PaperRuns>> = OnceLock::new();
    DATA.get_or_init(|| sehgal2022_runs().ok())
        .as_ref()?
        .runs(table, method, task)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::sehgal2022;

    /// The decimals a cell is printed with (its shortest representation).
    fn decimals(x: f64) -> i32 {
        let text = format!("{x}");
        text.split_once('.').map_or(0, |(_, f)| f.len() as i32)
    }

    /// Whether `mean` rounds to `cell` at the digits the cell is printed with.
    fn equal_to_printed(mean: f64, cell: f64) -> bool {
        (mean - cell).abs() <= 0.5 * 10f64.powi(-decimals(cell)) + 1e-9 * cell.abs().max(1.0)
    }

    fn mean(x: &[f64]) -> f64 {
        x.iter().sum::<f64>() / x.len() as f64
    }

    #[test]
    fn every_list_has_ten_runs_and_the_source_is_cited() {
        let data = sehgal2022_runs().unwrap();
        assert_eq!(data.source.runs, 10);
        assert_eq!(
            data.source.repository,
            "https://github.com/aralab-unr/ga-drl-aubo-ara-lab"
        );
        assert_eq!(data.source.path, "Experiments/Gym env analysis.xlsx");
        assert_eq!(data.source.commit.len(), 40);
        assert!(data.source.commit.chars().all(|c| c.is_ascii_hexdigit()));
        let paper = sehgal2022().unwrap();
        for table in PaperTable::ALL {
            for method in PaperMethod::ALL {
                for task in PaperTask::ALL {
                    let v = runs(table, method, task).unwrap();
                    assert_eq!(v.len(), paper.statistic.runs as usize);
                }
            }
        }
    }

    #[test]
    fn each_mean_is_the_papers_cell_except_the_listed_inconsistencies() {
        let paper = sehgal2022().unwrap();
        let data = sehgal2022_runs().unwrap();
        let mut differing = Vec::new();
        for table in PaperTable::ALL {
            for method in PaperMethod::ALL {
                for task in PaperTask::ALL {
                    let m = mean(data.runs(table, method, task).unwrap());
                    let cell = paper.value(table, method, task);
                    if equal_to_printed(m, cell) {
                        continue;
                    }
                    // A differing cell is one the data file doubts; where it gives the
                    // consistent value, that is the runs' mean.
                    let x = paper
                        .inconsistency_of(table, method, task)
                        .unwrap_or_else(|| {
                            panic!(
                                "{}.{}.{}: the runs' mean {m} is not the cell {cell}, and the \
                                 data file lists no inconsistency",
                                table.key(),
                                method.key(),
                                task.key()
                            )
                        });
                    if let Some(c) = x.corrected {
                        assert!(equal_to_printed(m, c), "{m} against corrected {c}");
                    }
                    differing.push((table, method, task));
                }
            }
        }
        // Exactly these two: PPO's door time is its 10th run's, its Slide time the mean of
        // the first and last runs.
        assert_eq!(
            differing,
            [
                (
                    PaperTable::RunningTime,
                    PaperMethod::Ppo,
                    PaperTask::FetchSlide
                ),
                (
                    PaperTable::RunningTime,
                    PaperMethod::Ppo,
                    PaperTask::DoorOpening
                ),
            ]
        );
        let slide = runs(
            PaperTable::RunningTime,
            PaperMethod::Ppo,
            PaperTask::FetchSlide,
        )
        .unwrap();
        assert!(equal_to_printed((slide[0] + slide[9]) / 2.0, 2_379.393));
        let door = runs(
            PaperTable::RunningTime,
            PaperMethod::Ppo,
            PaperTask::DoorOpening,
        )
        .unwrap();
        assert!(equal_to_printed(door[9], 997.779));
    }

    #[test]
    fn the_printed_digits_decide() {
        assert_eq!(decimals(3_069.981), 3);
        assert_eq!(decimals(324_961.0), 0);
        assert!(equal_to_printed(324_960.8, 324_961.0));
        assert!(!equal_to_printed(324_960.4, 324_961.0));
        assert!(equal_to_printed(47.2230001, 47.223));
        assert!(!equal_to_printed(47.2236, 47.223));
    }

    #[test]
    fn unknown_fields_short_lists_and_other_versions_are_refused() {
        let base = PAPER_RUNS_TOML;
        assert!(parse(base).is_ok());
        let unknown = base.replacen("runs = 10\n", "runs = 10\nextra = 1\n", 1);
        assert!(matches!(parse(&unknown), Err(PaperRunsError::Parse(_))));
        let version = base.replacen("schema_version = 1", "schema_version = 2", 1);
        assert!(matches!(
            parse(&version),
            Err(PaperRunsError::SchemaVersion { found: 2, .. })
        ));
        let short = base.replacen("runs = 10\n", "runs = 11\n", 1);
        assert!(matches!(parse(&short), Err(PaperRunsError::Invalid(_))));
        let negative = base.replacen("values = [6000.0,", "values = [-6000.0,", 1);
        assert!(matches!(parse(&negative), Err(PaperRunsError::Invalid(_))));
        assert!(matches!(parse("not toml ["), Err(PaperRunsError::Parse(_))));
    }
}

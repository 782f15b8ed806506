//! `progress.csv`: one line per epoch of a training run, flushed as each epoch ends, and its
//! reader (reports recompute every number from these files).

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::EpochRecord;

/// The columns every run has, in order; the agent's diagnostics follow them.
///
/// `train_success_100` is [`EpochRecord::train_success_rate`]: the success rate of the last
/// 100 training episodes (Stable-Baselines3's `rollout/success_rate`), empty until the first
/// training episode ended. Files written before it existed end their common columns at
/// `test_mean_return` ([`LEGACY_PROGRESS_COLUMNS`]); [`read_progress`] reads both.
pub const PROGRESS_COLUMNS: [&str; 9] = [
    "epoch",
    "env_steps",
    "episodes",
    "gradient_steps",
    "wall_s",
    "env_s",
    "test_success_rate",
    "test_mean_return",
    "train_success_100",
];

/// How many of [`PROGRESS_COLUMNS`] every `progress.csv` has: older files stop after
/// `test_mean_return` (their diagnostics follow it).
pub const LEGACY_PROGRESS_COLUMNS: usize = 8;

/// Appends epoch records to a `progress.csv`.
#[derive(Debug)]
pub struct ProgressCsv {
    out: BufWriter<File>,
    diagnostics: Vec<String>,
}

impl ProgressCsv {
    /// The file name inside a run directory.
    pub const FILE: &'static str = "progress.csv";

    /// Creates (or truncates) `path` and writes the header: the common columns, then
    /// `diagnostics` (the agent's own, by name).
    pub fn create(path: &Path, diagnostics: Vec<String>) -> io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        let mut header = PROGRESS_COLUMNS.join(",");
        for name in &diagnostics {
            header.push(',');
            header.push_str(name);
        }
        writeln!(out, "{header}")?;
        out.flush()?;
        Ok(Self { out, diagnostics })
    }

    /// Appends one epoch and syncs it, so neither a kill nor a power loss loses a finished epoch.
    pub fn append(&mut self, r: &EpochRecord) -> io::Result<()> {
        let mut line = format!(
            "{},{},{},{},{:.3},{:.3},{},{},",
            r.epoch,
            r.env_steps,
            r.episodes,
            r.gradient_steps,
            r.wall_s,
            r.env_s,
            r.test_success_rate,
            r.test_mean_return
        );
        // Empty until the first training episode ended; shortest round-trip digits otherwise.
        if let Some(rate) = r.train_success_rate {
            line.push_str(&rate.to_string());
        }
        for name in &self.diagnostics {
            line.push(',');
            // Empty where the epoch measured nothing (an on-policy epoch without an update).
            if let Some((_, v)) = r.diagnostics.iter().find(|(n, _)| n == name) {
                if v.is_finite() {
                    line.push_str(&v.to_string());
                }
            }
        }
        writeln!(self.out, "{line}")?;
        self.out.flush()?;
        // On disk before run.json, which a resume trusts, can follow it.
        self.out.get_ref().sync_data()
    }
}

/// The common columns of one `progress.csv` line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressRow {
    /// 1-based epoch.
    pub epoch: u32,
    /// Training env steps so far.
    pub env_steps: u64,
    /// Training episodes so far.
    pub episodes: u64,
    /// Gradient steps so far.
    pub gradient_steps: u64,
    /// Training and test seconds so far (setup excluded).
    pub wall_s: f64,
    /// Of `wall_s`, seconds inside the envs.
    pub env_s: f64,
    /// Test success rate after the epoch.
    pub test_success_rate: f64,
    /// Mean test return after the epoch.
    pub test_mean_return: f64,
    /// `train_success_100`: the success rate of the last 100 training episodes; `None` where
    /// the cell is empty (no training episode had ended) or the file predates the column.
    pub train_success_rate: Option<f64>,
}

/// Reads the common columns of every complete line of a `progress.csv` (a line a kill cut
/// short is ignored); the error names the file and line. A file written before
/// `train_success_100` existed (its header has the first [`LEGACY_PROGRESS_COLUMNS`] columns, then
/// the diagnostics) reads with `train_success_rate: None`.
pub fn read_progress(path: &Path) -> io::Result<Vec<ProgressRow>> {
    let text = std::fs::read_to_string(path)?;
    let bad = |line: usize, what: String| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{} line {line}: {what}", path.display()),
        )
    };
    let mut lines = text.split_inclusive('\n');
    let header = lines.next().unwrap_or_default();
    let names: Vec<&str> = header.trim_end().split(',').collect();
    let legacy = LEGACY_PROGRESS_COLUMNS;
    if names.len() < legacy || names[..legacy] != PROGRESS_COLUMNS[..legacy] {
        return Err(bad(
            1,
            format!("expected the columns {}", PROGRESS_COLUMNS.join(",")),
        ));
    }
    // `train_success_100` right after the legacy columns, or (an older file) not at all.
    let has_train_success = names.get(legacy) == Some(&PROGRESS_COLUMNS[legacy]);
    let columns = if has_train_success {
        PROGRESS_COLUMNS.len()
    } else {
        legacy
    };
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        if !line.ends_with('\n') {
            break;
        }
        let cells: Vec<&str> = line.trim_end().split(',').collect();
        if cells.len() < columns {
            return Err(bad(
                i + 2,
                format!("{} cells, expected {}", cells.len(), names.len()),
            ));
        }
        let f = |k: usize| {
            cells[k]
                .parse::<f64>()
                .map_err(|e| bad(i + 2, format!("`{}`: {e}", PROGRESS_COLUMNS[k])))
        };
        let u = |k: usize| {
            cells[k]
                .parse::<u64>()
                .map_err(|e| bad(i + 2, format!("`{}`: {e}", PROGRESS_COLUMNS[k])))
        };
        rows.push(ProgressRow {
            epoch: u32::try_from(u(0)?).map_err(|e| bad(i + 2, format!("`epoch`: {e}")))?,
            env_steps: u(1)?,
            episodes: u(2)?,
            gradient_steps: u(3)?,
            wall_s: f(4)?,
            env_s: f(5)?,
            test_success_rate: f(6)?,
            test_mean_return: f(7)?,
            train_success_rate: if has_train_success && !cells[legacy].is_empty() {
                Some(f(legacy)?)
            } else {
                None
            },
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_rows_read_back_and_a_cut_line_is_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("progress.csv");
        let mut csv = ProgressCsv::create(&path, vec!["loss".into()]).unwrap();
        for epoch in 1..=3u32 {
            csv.append(&EpochRecord {
                epoch,
                env_steps: u64::from(epoch) * 100,
                episodes: u64::from(epoch) * 2,
                gradient_steps: u64::from(epoch) * 40,
                wall_s: f64::from(epoch) * 1.5,
                env_s: 0.25,
                test_success_rate: f64::from(epoch) / 4.0,
                test_mean_return: -3.0,
                train_success_rate: Some(0.5),
                diagnostics: vec![("loss".into(), 0.5)],
            })
            .unwrap();
        }
        drop(csv);
        let mut text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("epoch,env_steps,episodes,gradient_steps,wall_s,env_s,"));
        text.push_str("4,400,8");
        std::fs::write(&path, text).unwrap();
        let rows = read_progress(&path).unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[2].env_steps, 300);
        assert_eq!(rows[1].test_success_rate, 0.5);
        assert_eq!(rows[0].wall_s, 1.5);
        std::fs::write(&path, "epoch,x\n1,2\n").unwrap();
        assert!(read_progress(&path).is_err());
    }

    #[test]
    fn the_training_success_column_round_trips_empty_until_an_episode_ended() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("progress.csv");
        let mut csv = ProgressCsv::create(&path, vec!["loss".into(), "q".into()]).unwrap();
        let rates = [None, Some(0.0), Some(2.0 / 3.0), Some(0.37), Some(1.0)];
        let records: Vec<EpochRecord> = rates
            .iter()
            .enumerate()
            .map(|(i, rate)| EpochRecord {
                epoch: i as u32 + 1,
                env_steps: 50 * (i as u64 + 1),
                episodes: i as u64,
                test_success_rate: 0.25,
                test_mean_return: -1.5,
                train_success_rate: *rate,
                // No value for `loss` in the first epoch: an empty cell after the new one.
                diagnostics: if i == 0 {
                    vec![]
                } else {
                    vec![("loss".into(), 0.5), ("q".into(), -2.0)]
                },
                ..EpochRecord::default()
            })
            .collect();
        for r in &records {
            csv.append(r).unwrap();
        }
        drop(csv);
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,\
             test_mean_return,train_success_100,loss,q"
        );
        assert_eq!(lines[1], "1,50,0,0,0.000,0.000,0.25,-1.5,,,");
        assert!(lines[3].starts_with("3,150,2,0,0.000,0.000,0.25,-1.5,0.6666666666666666,0.5,"));
        let rows = read_progress(&path).unwrap();
        let read: Vec<Option<f64>> = rows.iter().map(|r| r.train_success_rate).collect();
        assert_eq!(read, rates, "bit for bit");
        assert_eq!(rows[4].test_mean_return, -1.5);
        assert_eq!(rows[4].episodes, 4);
        // A cell that is not a number is an error naming the column.
        std::fs::write(&path, text.replace(",0.37,", ",x,")).unwrap();
        let err = read_progress(&path).unwrap_err().to_string();
        assert!(
            err.contains("train_success_100") && err.contains("line 5"),
            "{err}"
        );
    }

    #[test]
    fn a_file_from_before_the_training_success_column_reads_with_none() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("progress.csv");
        // As ProgressCsv wrote it before `train_success_100`: diagnostics right after
        // `test_mean_return`, and one without any.
        for (text, epochs) in [
            (
                "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,\
                 test_mean_return,critic_loss,actor_loss,q_mean\n\
                 1,1000,20,20,0.512,0.101,0.35,-31.5,0.02,1.5,-1.25\n\
                 2,2000,40,40,1.020,0.200,0.6,-20,,1.25,-1\n",
                2,
            ),
            (
                "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,\
                 test_mean_return\n\
                 1,1000,20,20,0.512,0.101,0.35,-31.5\n",
                1,
            ),
        ] {
            std::fs::write(&path, text).unwrap();
            let rows = read_progress(&path).unwrap();
            assert_eq!(rows.len(), epochs);
            assert_eq!(rows[0].test_success_rate, 0.35);
            assert_eq!(rows[0].test_mean_return, -31.5);
            assert_eq!(rows[epochs - 1].env_steps, 1000 * epochs as u64);
            assert!(rows.iter().all(|r| r.train_success_rate.is_none()));
        }
        // The new header with a line short of its column is refused.
        std::fs::write(
            &path,
            "epoch,env_steps,episodes,gradient_steps,wall_s,env_s,test_success_rate,\
             test_mean_return,train_success_100\n1,1000,20,20,0.5,0.1,0.35,-31.5\n",
        )
        .unwrap();
        assert!(read_progress(&path).is_err());
    }
}

//! `progress.csv`: one line per epoch of a training run, flushed as each epoch ends, and its
//! reader (reports recompute every number from these files).

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::EpochRecord;

/// The columns every run has, in order; the agent's diagnostics follow them.
pub const PROGRESS_COLUMNS: [&str; 8] = [
    "epoch",
    "env_steps",
    "episodes",
    "gradient_steps",
    "wall_s",
    "env_s",
    "test_success_rate",
    "test_mean_return",
];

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

    /// Appends one epoch and flushes it, so a kill loses no finished epoch.
    pub fn append(&mut self, r: &EpochRecord) -> io::Result<()> {
        let mut line = format!(
            "{},{},{},{},{:.3},{:.3},{},{}",
            r.epoch,
            r.env_steps,
            r.episodes,
            r.gradient_steps,
            r.wall_s,
            r.env_s,
            r.test_success_rate,
            r.test_mean_return
        );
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
        self.out.flush()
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
}

/// Reads the common columns of every complete line of a `progress.csv` (a line a kill cut
/// short is ignored); the error names the file and line.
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
    if names.len() < PROGRESS_COLUMNS.len() || names[..PROGRESS_COLUMNS.len()] != PROGRESS_COLUMNS {
        return Err(bad(
            1,
            format!("expected the columns {}", PROGRESS_COLUMNS.join(",")),
        ));
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        if !line.ends_with('\n') {
            break;
        }
        let cells: Vec<&str> = line.trim_end().split(',').collect();
        if cells.len() < PROGRESS_COLUMNS.len() {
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
}

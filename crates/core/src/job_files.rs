//! The files through which an evaluation runs outside the driver's process (a cluster job):
//! the driver writes `pending/<index>.json` (the [`Job`]), the job — `gadrl evaluate DIR
//! --index I` — writes `records/<index>.json` (the [`Evaluation`]), each atomically, in the
//! tune directory on a filesystem both see. The driver alone appends to `evaluations.jsonl`.
//! Every file carries the tune's identity ([`tune_identity`]): a file left by an earlier tune
//! of another config in the same directory is refused, never taken for this one's.

use std::collections::BTreeSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{write_atomic, Evaluation, Job};

/// A tune's identity: a hash (FNV-1a, 64 bits, as 16 hex digits) of its resolved config as
/// JSON — what the tune is, not where it runs (the executor is not part of the config).
pub fn tune_identity(config: &serde_json::Value) -> String {
    let text = serde_json::to_string(config).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A tune directory's job files, for one tune.
#[derive(Debug, Clone)]
pub struct JobFiles {
    dir: PathBuf,
    tune: String,
}

/// `pending/<index>.json`.
#[derive(Serialize, Deserialize)]
struct PendingFile {
    tune: String,
    job: Job,
}

/// `records/<index>.json`.
#[derive(Serialize, Deserialize)]
struct RecordFile {
    tune: String,
    record: Evaluation,
}

fn invalid(path: &Path, e: impl std::fmt::Display) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {e}", path.display()),
    )
}

/// A job file of another tune: refused.
fn foreign(path: &Path, theirs: &str, ours: &str) -> io::Error {
    invalid(
        path,
        format!(
            "written for another tune (identity {theirs}, this tune's is {ours}): the \
             directory holds job files of an earlier tune of another config; remove its \
             pending/, records/ and slurm/, or use another directory"
        ),
    )
}

impl JobFiles {
    /// Jobs waiting to run.
    pub const PENDING: &'static str = "pending";
    /// Records jobs wrote.
    pub const RECORDS: &'static str = "records";
    /// A cluster executor's scripts and logs.
    pub const SLURM: &'static str = "slurm";

    /// The job files of the tune `tune` (its [`tune_identity`]) in the directory `dir`.
    pub fn new(dir: &Path, tune: &str) -> Self {
        Self {
            dir: dir.to_path_buf(),
            tune: tune.to_string(),
        }
    }

    /// The identity of the tune whose job `index` is pending in `dir` (what `gadrl evaluate`
    /// stamps its record with).
    pub fn pending_tune(dir: &Path, index: u64) -> io::Result<String> {
        let path = dir.join(Self::PENDING).join(format!("{index}.json"));
        let bytes = fs::read(&path)?;
        let file: PendingFile = serde_json::from_slice(&bytes).map_err(|e| invalid(&path, e))?;
        Ok(file.tune)
    }

    /// Whether `dir` holds job files (of any tune): a fresh tune refuses to start over them.
    pub fn any_in(dir: &Path) -> io::Result<Option<PathBuf>> {
        for sub in [Self::PENDING, Self::RECORDS, Self::SLURM] {
            let path = dir.join(sub);
            match fs::read_dir(&path) {
                Ok(mut entries) => {
                    if entries.next().is_some() {
                        return Ok(Some(path));
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(e),
            }
        }
        Ok(None)
    }

    /// Where job `index` is described.
    pub fn pending_path(&self, index: u64) -> PathBuf {
        self.dir.join(Self::PENDING).join(format!("{index}.json"))
    }

    /// Where job `index` writes its record.
    pub fn record_path(&self, index: u64) -> PathBuf {
        self.dir.join(Self::RECORDS).join(format!("{index}.json"))
    }

    /// Writes a job's description (before it is submitted).
    pub fn write_pending(&self, job: &Job) -> io::Result<()> {
        let path = self.pending_path(job.candidate.index);
        fs::create_dir_all(self.dir.join(Self::PENDING))?;
        let file = PendingFile {
            tune: self.tune.clone(),
            job: job.clone(),
        };
        let bytes = serde_json::to_vec_pretty(&file).map_err(|e| invalid(&path, e))?;
        write_atomic(&path, &bytes)
    }

    /// Reads job `index`'s description; one written for another tune is an error.
    pub fn read_pending(&self, index: u64) -> io::Result<Job> {
        let path = self.pending_path(index);
        let bytes = fs::read(&path)?;
        let file: PendingFile = serde_json::from_slice(&bytes).map_err(|e| invalid(&path, e))?;
        if file.tune != self.tune {
            return Err(foreign(&path, &file.tune, &self.tune));
        }
        Ok(file.job)
    }

    /// Writes a finished job's record (from the job).
    pub fn write_record(&self, record: &Evaluation) -> io::Result<()> {
        let path = self.record_path(record.index);
        fs::create_dir_all(self.dir.join(Self::RECORDS))?;
        let file = RecordFile {
            tune: self.tune.clone(),
            record: record.clone(),
        };
        let bytes = serde_json::to_vec(&file).map_err(|e| invalid(&path, e))?;
        write_atomic(&path, &bytes)
    }

    /// The indices with a record, by listing `records/` (on NFS a listing revalidates what a
    /// lookup by name may serve stale from its cache); temporary files are not records.
    pub fn recorded(&self) -> io::Result<BTreeSet<u64>> {
        let entries = match fs::read_dir(self.dir.join(Self::RECORDS)) {
            Ok(e) => e,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(BTreeSet::new()),
            Err(e) => return Err(e),
        };
        let mut indices = BTreeSet::new();
        for entry in entries {
            if let Some(i) = entry?
                .file_name()
                .to_str()
                .and_then(|n| n.strip_suffix(".json"))
                .and_then(|n| n.parse().ok())
            {
                indices.insert(i);
            }
        }
        Ok(indices)
    }

    /// Job `index`'s record, if it wrote one; one written for another tune is an error.
    pub fn read_record(&self, index: u64) -> io::Result<Option<Evaluation>> {
        let path = self.record_path(index);
        let bytes = match fs::read(&path) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e),
        };
        let file: RecordFile = serde_json::from_slice(&bytes).map_err(|e| invalid(&path, e))?;
        if file.tune != self.tune {
            return Err(foreign(&path, &file.tune, &self.tune));
        }
        Ok(Some(file.record))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Candidate, EvalStatus, Hyperparams};

    #[test]
    fn a_job_and_its_record_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let files = JobFiles::new(dir.path(), "0123456789abcdef");
        let job = Job {
            candidate: Candidate {
                index: 7,
                genome: None,
                hyperparams: Hyperparams::default(),
                must_beat: Some(0.5),
            },
            seeds: vec![3, 4],
        };
        assert!(files.read_record(7).unwrap().is_none());
        assert!(files.recorded().unwrap().is_empty());
        files.write_pending(&job).unwrap();
        assert_eq!(files.read_pending(7).unwrap(), job);
        let record = Evaluation::untrained(&job.candidate, &job.seeds, EvalStatus::Ok);
        files.write_record(&record).unwrap();
        assert_eq!(files.read_record(7).unwrap(), Some(record));
        fs::write(dir.path().join("records/.8.json.1.0.tmp"), b"{").unwrap();
        assert_eq!(files.recorded().unwrap(), BTreeSet::from([7]));
        assert_eq!(
            JobFiles::pending_tune(dir.path(), 7).unwrap(),
            "0123456789abcdef"
        );
        assert!(JobFiles::any_in(dir.path()).unwrap().is_some());
        assert!(JobFiles::any_in(&dir.path().join("none"))
            .unwrap()
            .is_none());

        // Another tune's view of the same directory refuses both files, naming them.
        let other = JobFiles::new(dir.path(), "fedcba9876543210");
        let err = other.read_record(7).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert!(
            err.to_string().contains("records/7.json") && err.to_string().contains("another tune"),
            "{err}"
        );
        assert!(other.read_pending(7).is_err());
    }

    #[test]
    fn the_identity_follows_the_config() {
        let a = serde_json::json!({"seed": 1, "objective": {"type": "train", "env": "a"}});
        let b = serde_json::json!({"seed": 1, "objective": {"type": "train", "env": "b"}});
        assert_eq!(tune_identity(&a), tune_identity(&a.clone()));
        assert_ne!(tune_identity(&a), tune_identity(&b));
        assert_eq!(tune_identity(&a).len(), 16);
    }

    /// A child bred once a population member failed must beat −∞: its job file must read
    /// back equal (it was written as null and read as "no bound", so a restarted driver did
    /// not know its own running task and submitted it again).
    #[test]
    fn a_bound_of_minus_infinity_reads_back_as_itself() {
        let dir = tempfile::tempdir().unwrap();
        let files = JobFiles::new(dir.path(), "t");
        for (index, must_beat) in [(1, Some(f64::NEG_INFINITY)), (2, None), (3, Some(0.25))] {
            let job = Job {
                candidate: Candidate {
                    index,
                    genome: None,
                    hyperparams: Hyperparams::default(),
                    must_beat,
                },
                seeds: vec![9],
            };
            files.write_pending(&job).unwrap();
            assert_eq!(files.read_pending(index).unwrap(), job, "{must_beat:?}");
        }
        let text = std::fs::read_to_string(dir.path().join("pending/1.json")).unwrap();
        assert!(text.contains("\"-inf\""), "{text}");
        // Files written before: a number still reads, a bad string is refused.
        let bad: Result<Candidate, _> = serde_json::from_str(
            r#"{"index":1,"genome":null,"hyperparams":{},"must_beat":"lots"}"#,
        );
        assert!(bad.is_err());
    }
}

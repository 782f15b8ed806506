//! The files through which an evaluation runs outside the driver's process (a cluster job):
//! the driver writes `pending/<index>.json` (the [`Job`]), the job — `gadrl evaluate DIR
//! --index I` — writes `records/<index>.json` (the [`Evaluation`]), each atomically, in the
//! tune directory on a filesystem both see. The driver alone appends to `evaluations.jsonl`.

use std::collections::BTreeSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::{write_atomic, Evaluation, Job};

/// A tune directory's job files.
#[derive(Debug, Clone)]
pub struct JobFiles {
    dir: PathBuf,
}

fn invalid(path: &Path, e: serde_json::Error) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {e}", path.display()),
    )
}

impl JobFiles {
    /// Jobs waiting to run.
    pub const PENDING: &'static str = "pending";
    /// Records jobs wrote.
    pub const RECORDS: &'static str = "records";

    /// The job files of the tune directory `dir`.
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
        }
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
        let bytes = serde_json::to_vec_pretty(job).map_err(|e| invalid(&path, e))?;
        write_atomic(&path, &bytes)
    }

    /// Reads job `index`'s description.
    pub fn read_pending(&self, index: u64) -> io::Result<Job> {
        let path = self.pending_path(index);
        let bytes = fs::read(&path)?;
        serde_json::from_slice(&bytes).map_err(|e| invalid(&path, e))
    }

    /// Writes a finished job's record (from the job).
    pub fn write_record(&self, record: &Evaluation) -> io::Result<()> {
        let path = self.record_path(record.index);
        fs::create_dir_all(self.dir.join(Self::RECORDS))?;
        let bytes = serde_json::to_vec(record).map_err(|e| invalid(&path, e))?;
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

    /// Job `index`'s record, if it wrote one.
    pub fn read_record(&self, index: u64) -> io::Result<Option<Evaluation>> {
        let path = self.record_path(index);
        match fs::read(&path) {
            Ok(bytes) => serde_json::from_slice(&bytes)
                .map(Some)
                .map_err(|e| invalid(&path, e)),
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Candidate, EvalStatus, Hyperparams};

    #[test]
    fn a_job_and_its_record_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let files = JobFiles::new(dir.path());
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
    }

    /// A child bred once a population member failed must beat −∞: its job file must read
    /// back equal (it was written as null and read as "no bound", so a restarted driver did
    /// not know its own running task and submitted it again).
    #[test]
    fn a_bound_of_minus_infinity_reads_back_as_itself() {
        let dir = tempfile::tempdir().unwrap();
        let files = JobFiles::new(dir.path());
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

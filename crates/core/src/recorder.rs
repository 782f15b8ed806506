//! Tune results on disk: `evaluations.jsonl` appended and flushed per evaluation, `state.json`
//! and `best.json` replaced atomically.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::{BestRecord, DirLock, Evaluation, Resumed, TuneState};

/// Where a tune's results go. The [`crate::Tuner`] appends every evaluation as it finishes and
/// replaces the checkpoint and the best-so-far after every batch; [`TuneRecorder`] keeps
/// them in files, [`MemoryRecorder`] in memory (library use, tests).
pub trait Recorder {
    /// Appends one finished evaluation; it must survive a kill once this returns.
    fn append(&mut self, evaluation: &Evaluation) -> io::Result<()>;
    /// Replaces the checkpoint.
    fn write_state(&mut self, state: &TuneState) -> io::Result<()>;
    /// Replaces the best-so-far.
    fn write_best(&mut self, best: &BestRecord) -> io::Result<()>;
}

/// A recorder that keeps everything in memory.
#[derive(Debug, Clone, Default)]
pub struct MemoryRecorder {
    /// Every evaluation, in the order appended.
    pub evaluations: Vec<Evaluation>,
    /// The last checkpoint.
    pub state: Option<TuneState>,
    /// The last best-so-far.
    pub best: Option<BestRecord>,
}

impl Recorder for MemoryRecorder {
    fn append(&mut self, evaluation: &Evaluation) -> io::Result<()> {
        self.evaluations.push(evaluation.clone());
        Ok(())
    }

    fn write_state(&mut self, state: &TuneState) -> io::Result<()> {
        self.state = Some(state.clone());
        Ok(())
    }

    fn write_best(&mut self, best: &BestRecord) -> io::Result<()> {
        self.best = Some(best.clone());
        Ok(())
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename, so readers (and a resume
/// after a kill) see the old file or the new one, never half of one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// As [`write_atomic`], with the contents streamed by `write` into a buffered writer (a large
/// file — a saved agent — is never held in memory whole).
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut io::BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    // `create_new`: never follows a link planted at the temporary name, never shares it; a
    // name taken (by a link, say) is passed over for the next.
    let mut attempt = 0;
    let (tmp, file) = loop {
        let tmp = temporary_beside(path);
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => break (tmp, file),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 100 => attempt += 1,
            Err(e) => return Err(e),
        }
    };
    let written = (|| {
        let mut w = io::BufWriter::new(file);
        write(&mut w)?;
        let f = w.into_inner().map_err(io::IntoInnerError::into_error)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written?;
    sync_parent(path)
}

/// The counter that makes temporary names unique within this process.
static NEXT_TEMPORARY: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// A temporary name beside `path`, unique to this process and call: `.<name>.<pid>.<n>.tmp`.
fn temporary_beside(path: &Path) -> PathBuf {
    let n = NEXT_TEMPORARY.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Syncs the directory holding `path`, so a rename into it survives a power loss (where the
/// platform can open a directory; elsewhere the rename is what the OS makes of it).
pub fn sync_parent(path: &Path) -> io::Result<()> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match File::open(parent) {
        Ok(dir) => match dir.sync_all() {
            // Some filesystems refuse fsync on a directory; the data itself is synced.
            Err(e) if e.kind() == io::ErrorKind::InvalidInput => Ok(()),
            other => other,
        },
        Err(_) => Ok(()),
    }
}

/// The file recorder: the files of one tune directory, locked while it lives.
#[derive(Debug)]
pub struct TuneRecorder {
    dir: PathBuf,
    /// The log, opened for appending at the first append of a resumed tune (so a resume that
    /// is refused changes no file).
    evaluations: Option<File>,
    /// A resumed log's length without the line a kill cut short, cut to at the first append.
    truncate_to: Option<u64>,
    lock: DirLock,
}

impl TuneRecorder {
    /// Name of the append-only evaluation log.
    pub const EVALUATIONS: &'static str = "evaluations.jsonl";
    /// Name of the checkpoint.
    pub const STATE: &'static str = "state.json";
    /// Name of the best-so-far summary.
    pub const BEST: &'static str = "best.json";

    /// Whether `dir` holds a tune that was started (a checkpoint or an evaluation log).
    pub fn holds_tune(dir: &Path) -> bool {
        dir.join(Self::STATE).exists() || dir.join(Self::EVALUATIONS).exists()
    }

    /// Opens the tune in `dir` for writing: with `resume`, continues the one there (its state
    /// and records, for [`crate::Tuner::run`]) or starts a fresh one if `dir` holds none;
    /// without, starts a fresh one and fails if `dir` already holds a tune. Fails if another
    /// process holds the directory's lock.
    pub fn open(dir: &Path, resume: bool) -> io::Result<(Self, Option<Resumed>)> {
        if resume && Self::holds_tune(dir) {
            let (recorder, state, records) = Self::resume(dir)?;
            Ok((recorder, Some((state, records))))
        } else {
            Ok((Self::create(dir)?, None))
        }
    }

    /// Starts a fresh tune in `dir` (created if needed). Fails if `dir` already holds one or
    /// another process holds its lock.
    pub fn create(dir: &Path) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        let lock = DirLock::acquire(dir)?;
        if Self::holds_tune(dir) {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} already holds a tune (resume it with --resume, or pick another --out)",
                    dir.display()
                ),
            ));
        }
        // Job files of an earlier tune (its log removed) would be read as this one's.
        if let Some(leftover) = crate::JobFiles::any_in(dir)? {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} holds job files of an earlier tune ({}): remove them, or pick another \
                     --out",
                    dir.display(),
                    leftover.display()
                ),
            ));
        }
        let evaluations = OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join(Self::EVALUATIONS))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            evaluations: Some(evaluations),
            truncate_to: None,
            lock,
        })
    }

    /// Reopens the tune in `dir`: its state (if one was written) and every complete
    /// evaluation record. A record cut off by a kill is dropped from the file when the first
    /// new record is appended (until then no file changes, so a resume the tuner refuses
    /// leaves the directory as it was). Fails if another process holds the directory's lock.
    pub fn resume(dir: &Path) -> io::Result<(Self, Option<TuneState>, Vec<Evaluation>)> {
        let lock = DirLock::acquire(dir)?;
        let state_path = dir.join(Self::STATE);
        let state = match fs::read(&state_path) {
            Ok(bytes) => Some(serde_json::from_slice(&bytes).map_err(|e| {
                io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!("{}: {e}", state_path.display()),
                )
            })?),
            Err(e) if e.kind() == io::ErrorKind::NotFound => None,
            Err(e) => return Err(e),
        };
        let log = dir.join(Self::EVALUATIONS);
        let (records, truncate_to) = read_complete_records(&log)?;
        Ok((
            Self {
                dir: dir.to_path_buf(),
                evaluations: None,
                truncate_to,
                lock,
            },
            state,
            records,
        ))
    }

    /// Reads every complete evaluation record of the tune in `dir` without opening it for
    /// writing (no lock; a line being written is skipped). No log: no records.
    pub fn read_evaluations(dir: &Path) -> io::Result<Vec<Evaluation>> {
        read_jsonl(&dir.join(Self::EVALUATIONS))
    }

    /// The tune directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Fails once this recorder no longer holds the directory's lock (see
    /// [`DirLock::check_held`]); every write checks it first.
    pub fn check_held(&self) -> io::Result<()> {
        self.lock.check_held()
    }

    fn write_json<T: Serialize>(&self, name: &str, value: &T) -> io::Result<()> {
        self.lock.check_held()?;
        let mut bytes = serde_json::to_vec_pretty(value).map_err(io::Error::other)?;
        bytes.push(b'\n');
        write_atomic(&self.dir.join(name), &bytes)
    }

    /// The log, opened (and a torn last line cut) on first use.
    fn log(&mut self) -> io::Result<&mut File> {
        let file = match self.evaluations.take() {
            Some(f) => f,
            None => {
                let path = self.dir.join(Self::EVALUATIONS);
                if let Some(len) = self.truncate_to.take() {
                    let f = OpenOptions::new().write(true).open(&path)?;
                    f.set_len(len)?;
                    f.sync_data()?;
                }
                OpenOptions::new().create(true).append(true).open(&path)?
            }
        };
        Ok(self.evaluations.insert(file))
    }
}

impl Recorder for TuneRecorder {
    /// Appends one record and syncs it to disk, so neither a kill nor a power loss loses
    /// anything finished or leaves `state.json` counting a record the log lacks.
    fn append(&mut self, evaluation: &Evaluation) -> io::Result<()> {
        self.lock.check_held()?;
        let mut line = serde_json::to_vec(evaluation).map_err(io::Error::other)?;
        line.push(b'\n');
        let log = self.log()?;
        log.write_all(&line)?;
        log.flush()?;
        // On disk before any checkpoint that counts it is written.
        log.sync_data()
    }

    /// Replaces `state.json`.
    fn write_state(&mut self, state: &TuneState) -> io::Result<()> {
        self.write_json(Self::STATE, state)
    }

    /// Replaces `best.json`.
    fn write_best(&mut self, best: &BestRecord) -> io::Result<()> {
        self.write_json(Self::BEST, best)
    }
}

/// Opens a JSON-lines file for appending (created if missing), first cutting a last line a
/// kill left without its newline, so that the next line is not glued to it.
pub fn open_jsonl_append(path: &Path) -> io::Result<File> {
    match fs::read(path) {
        Ok(bytes) if bytes.last().is_some_and(|b| *b != b'\n') => {
            let keep = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
            let f = OpenOptions::new().write(true).open(path)?;
            f.set_len(keep as u64)?;
            f.sync_data()?;
        }
        Ok(_) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    OpenOptions::new().create(true).append(true).open(path)
}

/// Appends `value` as one JSON line in a single write, and syncs it to disk.
pub fn append_jsonl<T: Serialize>(file: &mut File, value: &T) -> io::Result<()> {
    let mut line = serde_json::to_vec(value).map_err(io::Error::other)?;
    line.push(b'\n');
    file.write_all(&line)?;
    file.sync_data()
}

/// Reads every complete (newline-terminated) line of a JSON-lines file as a `T`, skipping
/// blank lines: a last line a kill cut short is ignored, a line that does not parse is an
/// error naming the file and line. A missing file holds no records.
pub fn read_jsonl<T: serde::de::DeserializeOwned>(path: &Path) -> io::Result<Vec<T>> {
    let text = match fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    text.split_inclusive('\n')
        .enumerate()
        .filter(|(_, line)| line.ends_with('\n') && !line.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line.trim_end()).map_err(|e| {
                io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!("{} line {}: {e}", path.display(), i + 1),
                )
            })
        })
        .collect()
}

/// Reads every newline-terminated record, and the length to cut the file to when its last
/// line is one a kill cut short (`None`: nothing to cut). A torn line is skipped whatever
/// bytes it holds (even half of a UTF-8 sequence); a complete line that does not parse is an
/// error naming the file and record.
fn read_complete_records(path: &Path) -> io::Result<(Vec<Evaluation>, Option<u64>)> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok((Vec::new(), None)),
        Err(e) => return Err(e),
    };
    let total = file.metadata()?.len();
    let mut reader = BufReader::new(file);
    let mut records = Vec::new();
    let mut complete_len = 0u64;
    let mut line = Vec::new();
    loop {
        line.clear();
        let n = reader.read_until(b'\n', &mut line)?;
        if n == 0 || line.last() != Some(&b'\n') {
            break;
        }
        let record = serde_json::from_slice(&line).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{} record {}: {e}", path.display(), records.len() + 1),
            )
        })?;
        records.push(record);
        complete_len += n as u64;
    }
    Ok((records, (complete_len != total).then_some(complete_len)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Candidate, EvalStatus, Hyperparams};

    fn record(index: u64) -> Evaluation {
        let candidate = Candidate {
            index,
            genome: None,
            hyperparams: Hyperparams::new(),
            must_beat: None,
        };
        Evaluation::untrained(&candidate, &[index], EvalStatus::Ok)
    }

    #[test]
    fn open_creates_resumes_and_refuses_to_start_over_a_tune() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("tune");
        let (mut fresh, resumed) = TuneRecorder::open(&dir, true).unwrap();
        assert!(resumed.is_none(), "nothing to resume: a fresh tune");
        assert!(TuneRecorder::holds_tune(&dir));
        fresh.append(&record(0)).unwrap();
        assert!(
            TuneRecorder::open(&dir, true).is_err(),
            "the directory is locked while a recorder lives"
        );
        drop(fresh);
        let err = TuneRecorder::open(&dir, false).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::AlreadyExists, "{err}");
        let (_again, resumed) = TuneRecorder::open(&dir, true).unwrap();
        let (state, records) = resumed.expect("a tune to resume");
        assert!(state.is_none());
        assert_eq!(records, vec![record(0)]);
    }

    /// A recorder whose lock was taken from it (a `--break-lock` elsewhere) writes nothing
    /// more: each write fails saying the lock was lost, and the files stay as they were.
    #[test]
    fn a_recorder_that_lost_its_lock_writes_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("tune");
        let mut recorder = TuneRecorder::create(&dir).unwrap();
        recorder.append(&record(0)).unwrap();
        let log = fs::read(dir.join(TuneRecorder::EVALUATIONS)).unwrap();
        let lease =
            r#"{"host":"node-17","pid":4242,"gadrl":"0.1.0","token":"x","heartbeat_unix":1.0}"#;
        fs::write(dir.join(DirLock::FILE), lease).unwrap();
        let err = recorder.append(&record(1)).unwrap_err();
        assert!(err.to_string().contains("lost its lock"), "{err}");
        assert!(recorder.append(&record(2)).is_err(), "and stays lost");
        assert_eq!(fs::read(dir.join(TuneRecorder::EVALUATIONS)).unwrap(), log);
        assert!(!dir.join(TuneRecorder::BEST).exists());
        drop(recorder);
        assert_eq!(fs::read_to_string(dir.join(DirLock::FILE)).unwrap(), lease);
    }

    /// Links planted at the temporary names an atomic write will use are never written
    /// through: the names are passed over, the link targets keep their bytes.
    #[cfg(unix)]
    #[test]
    fn an_atomic_write_never_follows_a_planted_link() {
        let tmp = tempfile::tempdir().unwrap();
        let victim = tmp.path().join("victim");
        fs::write(&victim, b"precious").unwrap();
        let path = tmp.path().join("state.json");
        let next = NEXT_TEMPORARY.load(std::sync::atomic::Ordering::Relaxed);
        let mut links = Vec::new();
        for n in next..next + 8 {
            let link = tmp
                .path()
                .join(format!(".state.json.{}.{n}.tmp", std::process::id()));
            std::os::unix::fs::symlink(&victim, &link).unwrap();
            links.push(link);
        }
        write_atomic(&path, b"new").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert_eq!(fs::read(&victim).unwrap(), b"precious");
        assert!(
            links.iter().all(|l| l.is_symlink()),
            "a planted link was replaced"
        );
    }

    /// A torn last line (no newline: a kill inside the write) is cut before the next append,
    /// which would otherwise glue the two into one line that does not parse.
    #[test]
    fn appending_to_a_jsonl_file_cuts_a_torn_last_line() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("x.jsonl");
        fs::write(&path, b"{\"a\":1}\n{\"a\":").unwrap();
        let mut f = open_jsonl_append(&path).unwrap();
        append_jsonl(&mut f, &serde_json::json!({"a": 2})).unwrap();
        drop(f);
        assert_eq!(fs::read_to_string(&path).unwrap(), "{\"a\":1}\n{\"a\":2}\n");
        let values: Vec<serde_json::Value> = read_jsonl(&path).unwrap();
        assert_eq!(values.len(), 2);
        // Only a torn line at the start: cut to nothing.
        fs::write(&path, b"{\"a\"").unwrap();
        drop(open_jsonl_append(&path).unwrap());
        assert!(fs::read(&path).unwrap().is_empty());
    }

    /// A fresh tune refuses a directory holding another tune's job files (its log and state
    /// removed, its records left): they would be read as this tune's.
    #[test]
    fn a_fresh_tune_refuses_leftover_job_files() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("tune");
        for sub in ["records", "pending", "slurm"] {
            fs::create_dir_all(dir.join(sub)).unwrap();
            fs::write(dir.join(sub).join("3.json"), b"{}").unwrap();
            let err = TuneRecorder::open(&dir, true).unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::AlreadyExists, "{err}");
            assert!(err.to_string().contains(sub), "{err}");
            assert!(
                !dir.join(TuneRecorder::EVALUATIONS).exists(),
                "nothing written"
            );
            fs::remove_dir_all(dir.join(sub)).unwrap();
        }
        // Empty job directories are nothing left over.
        fs::create_dir_all(dir.join("records")).unwrap();
        assert!(TuneRecorder::open(&dir, false).is_ok());
    }

    /// A torn last line — here cut inside a UTF-8 sequence — is skipped on resume, and the
    /// file is left as it was until a new record is appended (a resume the tuner then refuses
    /// changes nothing); the first append cuts it.
    #[test]
    fn a_torn_line_is_cut_only_when_the_resumed_tune_appends() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("tune");
        let (mut fresh, _) = TuneRecorder::open(&dir, false).unwrap();
        fresh.append(&record(0)).unwrap();
        drop(fresh);
        let log = dir.join(TuneRecorder::EVALUATIONS);
        let mut bytes = fs::read(&log).unwrap();
        bytes.extend_from_slice(b"{\"index\":1,\"note\":\"\xc3");
        fs::write(&log, &bytes).unwrap();
        let (mut resumed, records) = TuneRecorder::resume(&dir).map(|(r, _, v)| (r, v)).unwrap();
        assert_eq!(records, vec![record(0)]);
        assert_eq!(fs::read(&log).unwrap(), bytes, "unchanged before an append");
        resumed.append(&record(1)).unwrap();
        drop(resumed);
        let (_, _, records) = TuneRecorder::resume(&dir).unwrap();
        assert_eq!(records, vec![record(0), record(1)]);

        // A deleted log: a resume (which the tuner may then refuse) creates no empty one.
        fs::remove_file(&log).unwrap();
        let (resumed, _, records) = TuneRecorder::resume(&dir).unwrap();
        assert!(records.is_empty());
        drop(resumed);
        assert!(!log.exists());
    }
}

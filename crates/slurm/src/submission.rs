//! A submission: one job array over some candidates, its batch script and the index file that
//! maps array task k to candidate `indices[k]` (read again when a restarted driver looks for
//! its running tasks).

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use gadrl_core::write_atomic;
use serde::{Deserialize, Serialize};

/// `slurm/submit-<n>.json`: the candidates of submission `n`, by array task.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Submission {
    /// Submission number within the tune directory.
    pub number: u64,
    /// Candidate index of each array task.
    pub indices: Vec<u64>,
}

/// The directory of scripts, index files and job output.
pub fn slurm_dir(tune_dir: &Path) -> PathBuf {
    tune_dir.join("slurm")
}

fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

impl Submission {
    fn stem(&self, tune_dir: &Path) -> PathBuf {
        slurm_dir(tune_dir).join(format!("submit-{}", self.number))
    }

    /// The batch script's path.
    pub fn script_path(&self, tune_dir: &Path) -> PathBuf {
        self.stem(tune_dir).with_extension("sh")
    }

    /// The batch script: array task k runs `gadrl evaluate DIR --index indices[k]`.
    pub fn script(&self, program: &Path, tune_dir: &Path) -> String {
        let mut s = format!(
            "#!/bin/sh\n# gadrl: submission {} of the tune in {}; array task k evaluates \
             candidate indices[k].\nset -eu\ncase \"$SLURM_ARRAY_TASK_ID\" in\n",
            self.number,
            // A newline in the path would end the comment and run the rest as a command.
            tune_dir
                .display()
                .to_string()
                .replace(|c: char| c.is_control(), "?")
        );
        for (k, index) in self.indices.iter().enumerate() {
            s.push_str(&format!("  {k}) index={index} ;;\n"));
        }
        s.push_str(
            "  *) echo \"gadrl: no candidate for array task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\n\
             esac\n",
        );
        s.push_str(&format!(
            "exec {} evaluate {} --index \"$index\"\n",
            quoted(program),
            quoted(tune_dir)
        ));
        s
    }

    /// Writes the index file and the script (before `sbatch`).
    pub fn write(&self, program: &Path, tune_dir: &Path) -> io::Result<()> {
        fs::create_dir_all(slurm_dir(tune_dir))?;
        let json = serde_json::to_vec_pretty(self)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
        write_atomic(&self.stem(tune_dir).with_extension("json"), &json)?;
        write_atomic(
            &self.script_path(tune_dir),
            self.script(program, tune_dir).as_bytes(),
        )
    }

    /// Reads submission `number`'s index file.
    pub fn read(tune_dir: &Path, number: u64) -> io::Result<Self> {
        let path = slurm_dir(tune_dir).join(format!("submit-{number}.json"));
        let bytes = fs::read(&path)?;
        serde_json::from_slice(&bytes).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {e}", path.display()),
            )
        })
    }

    /// The next unused submission number in `tune_dir` (numbers stay unique across restarts,
    /// so job names do too).
    pub fn next_number(tune_dir: &Path) -> io::Result<u64> {
        let dir = slurm_dir(tune_dir);
        let entries = match fs::read_dir(&dir) {
            Ok(e) => e,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
            Err(e) => return Err(e),
        };
        let mut next = 0;
        for entry in entries {
            let name = entry?.file_name();
            let name = name.to_string_lossy();
            if let Some(n) = name
                .strip_prefix("submit-")
                .and_then(|r| r.strip_suffix(".json"))
                .and_then(|n| n.parse::<u64>().ok())
            {
                next = next.max(n + 1);
            }
        }
        Ok(next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_maps_each_array_task_to_its_candidate() {
        let s = Submission {
            number: 3,
            indices: vec![10, 12],
        };
        let text = s.script(Path::new("/opt/it's/gadrl"), Path::new("/shared/t"));
        assert!(text.contains("  0) index=10 ;;\n  1) index=12 ;;\n"));
        assert!(text.contains("exec '/opt/it'\\''s/gadrl' evaluate '/shared/t' --index \"$index\""));
        // A newline in the directory stays inside the comment and the quoted argument.
        let odd = s.script(Path::new("/bin/gadrl"), Path::new("/shared/x\nrm -rf ~"));
        let commands: Vec<&str> = odd
            .lines()
            .filter(|l| !l.starts_with('#') && l.contains("rm -rf"))
            .collect();
        assert_eq!(commands, ["rm -rf ~' --index \"$index\""], "{odd}");
    }

    #[test]
    fn numbers_continue_after_the_highest_written() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(Submission::next_number(dir.path()).unwrap(), 0);
        for number in [0, 4] {
            Submission {
                number,
                indices: vec![1],
            }
            .write(Path::new("/bin/true"), dir.path())
            .unwrap();
        }
        assert_eq!(Submission::next_number(dir.path()).unwrap(), 5);
        assert_eq!(Submission::read(dir.path(), 4).unwrap().indices, vec![1]);
    }
}

//! `executor = { type = "slurm", ... }`: what is submitted, checked once before a tune starts.

use gadrl_core::{ConfigError, Executor, ExecutorConfig, ExecutorContext, ExecutorError};
use serde::{Deserialize, Serialize};

use crate::commands::{self, Command};
use crate::SlurmExecutor;

fn default_cpus() -> u32 {
    1
}
fn default_max_parallel() -> u32 {
    32
}
fn default_retries() -> u32 {
    1
}
fn default_poll_s() -> f64 {
    5.0
}
fn default_grace_s() -> f64 {
    // Above NFS's default attribute-cache limit (acdirmax 60 s).
    90.0
}

/// The Slurm executor's settings. Every evaluation is one array task running `gadrl
/// evaluate`; each batch the optimizer asks is one job array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmConfig {
    /// `--partition` (default: the cluster's default partition).
    #[serde(default)]
    pub partition: Option<String>,
    /// `--time`, the limit of one evaluation, in any of Slurm's formats (`"30"`,
    /// `"01:30:00"`, `"1-00:00:00"`; default: the partition's limit). A task that runs past
    /// it is lost ("TIMEOUT"), retried like any other lost task.
    #[serde(default)]
    pub time: Option<String>,
    /// `--cpus-per-task`; `gadrl evaluate` sizes its thread pool to it.
    #[serde(default = "default_cpus")]
    pub cpus_per_task: u32,
    /// Array tasks running at once (`--array=…%max_parallel`); the asynchronous GA keeps this
    /// many evaluations in flight.
    #[serde(default = "default_max_parallel")]
    pub max_parallel: u32,
    /// More `sbatch` arguments, passed as they are (`["--account=rl", "--mem=8G"]`). Those
    /// that would change what the driver follows are refused: `-J`/`--job-name`,
    /// `-a`/`--array`, `-M`/`--clusters`, `--wrap`, `-H`/`--hold`, `--parsable`, `-o`/`--output`,
    /// and arguments not starting with `-` (a script or its arguments).
    #[serde(default)]
    pub sbatch_args: Vec<String>,
    /// Times a task that ended without a record (failed, timed out, cancelled, node lost) is
    /// submitted again before the tune stops on it (resumable; nothing of it is recorded).
    #[serde(default = "default_retries")]
    pub retries: u32,
    /// Seconds between two looks at `squeue` and the records.
    #[serde(default = "default_poll_s")]
    pub poll_s: f64,
    /// Seconds a task Slurm reports ended (`scontrol`/`sacct`: COMPLETED, FAILED, TIMEOUT, …)
    /// may take for its record to show on the shared filesystem (attribute caching) before it
    /// counts as ended without one. Absence from `squeue` alone never ends a task.
    #[serde(default = "default_grace_s")]
    pub grace_s: f64,
}

impl Default for SlurmConfig {
    fn default() -> Self {
        Self {
            partition: None,
            time: None,
            cpus_per_task: default_cpus(),
            max_parallel: default_max_parallel(),
            sbatch_args: Vec::new(),
            retries: default_retries(),
            poll_s: default_poll_s(),
            grace_s: default_grace_s(),
        }
    }
}

impl SlurmConfig {
    /// Checks the fields alone (no Slurm command runs).
    pub fn validate_fields(&self) -> Result<(), ConfigError> {
        ConfigError::count("cpus_per_task", u64::from(self.cpus_per_task), 4_096)?;
        ConfigError::count("max_parallel", u64::from(self.max_parallel), 100_000)?;
        if self.retries > 100 {
            return Err(ConfigError::new(
                "retries",
                format!("must be at most 100, got {}", self.retries),
            ));
        }
        ConfigError::within("poll_s", self.poll_s, 0.1, 3_600.0)?;
        for (i, arg) in self.sbatch_args.iter().enumerate() {
            // A value may follow its option as the next argument (`"--mem", "8G"`).
            let is_value = i > 0 && {
                let prev = &self.sbatch_args[i - 1];
                prev.starts_with('-') && !prev.contains('=') && !arg.starts_with('-')
            };
            if is_value {
                continue;
            }
            if let Some(why) = refused_sbatch_arg(arg) {
                return Err(ConfigError::new(
                    "sbatch_args",
                    format!("argument {i} ({arg:?}) is not allowed: {why}"),
                ));
            }
        }
        ConfigError::within("grace_s", self.grace_s, 0.0, 3_600.0)?;
        if let Some(t) = &self.time {
            let ok = !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_digit() || c == ':' || c == '-');
            if !ok || commands::time_limit_s(t).is_none() {
                return Err(ConfigError::new(
                    "time",
                    format!(
                        "must be a Slurm time limit (minutes, \"HH:MM:SS\" or \"D-HH:MM:SS\"), \
                         got {t:?}"
                    ),
                ));
            }
        }
        if let Some(p) = &self.partition {
            if p.is_empty() || p.contains([',', ' ']) {
                return Err(ConfigError::new(
                    "partition",
                    format!("must be one partition name, got {p:?}"),
                ));
            }
        }
        Ok(())
    }
}

/// Why `arg` may not be among `sbatch_args`, if it may not.
fn refused_sbatch_arg(arg: &str) -> Option<&'static str> {
    let name = arg.split('=').next().unwrap_or(arg);
    const LONG: [(&str, &str); 7] = [
        ("--job-name", "the driver names its jobs to find them again"),
        ("--array", "the driver sizes its own arrays"),
        (
            "--clusters",
            "the driver follows jobs on the cluster it runs on",
        ),
        ("--wrap", "the driver submits its own batch script"),
        ("--hold", "a held job would wait for ever"),
        ("--parsable", "the driver sets it"),
        (
            "--output",
            "the driver reads each task's output from its own place",
        ),
    ];
    if let Some((_, why)) = LONG.iter().find(|(l, _)| *l == name) {
        return Some(why);
    }
    // Short options, alone or with their value attached (`-Jname`, `-a0-3`).
    for (short, long) in [("-J", 0), ("-a", 1), ("-M", 2), ("-H", 4), ("-o", 6)] {
        if arg.starts_with(short) && !arg.starts_with("--") {
            return Some(LONG[long].1);
        }
    }
    if !arg.starts_with('-') {
        return Some(
            "a script or its arguments (write options as `--name=value`): the driver submits \
             its own script",
        );
    }
    None
}

#[typetag::serde(name = "slurm")]
impl ExecutorConfig for SlurmConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        self.validate_fields()?;
        for program in ["sbatch", "squeue", "scancel", "scontrol"] {
            if !commands::on_path(program) {
                return Err(ConfigError::new(
                    "type",
                    format!(
                        "the slurm executor needs `{program}` on PATH and it is not there (run \
                         the tune on a login node of the cluster)"
                    ),
                ));
            }
        }
        if let Some(p) = &self.partition {
            let listed = Command::new("sinfo", ["--noheader", "--format=%R"])
                .output()
                .map_err(|e| ConfigError::new("partition", e.to_string()))?;
            let names: Vec<&str> = listed.split_whitespace().collect();
            if !names.contains(&p.as_str()) {
                return Err(ConfigError::new(
                    "partition",
                    format!(
                        "no partition {p:?} on this cluster (sinfo lists: {})",
                        names.join(", ")
                    ),
                ));
            }
        }
        // A task asking for more time than its partition allows pends for ever
        // (PartitionTimeLimit): refused here instead.
        if let Some(asked) = self.time.as_deref().and_then(commands::time_limit_s) {
            let limit = commands::partition_time_limit_s(self.partition.as_deref())
                .map_err(|e| ConfigError::new("time", e.to_string()))?;
            if let Some(limit) = limit.filter(|&l| asked > l) {
                return Err(ConfigError::new(
                    "time",
                    format!(
                        "{:?} ({asked} s) is above the time limit of partition {} ({limit} s): \
                         its tasks would wait for ever",
                        self.time.as_deref().unwrap_or_default(),
                        self.partition.as_deref().unwrap_or("(the default)")
                    ),
                ));
            }
        }
        Ok(())
    }

    fn build(&self, context: &ExecutorContext) -> Result<Box<dyn Executor>, ExecutorError> {
        Ok(Box::new(SlurmExecutor::new(self.clone(), context)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_args(args: &[&str]) -> Result<(), ConfigError> {
        SlurmConfig {
            sbatch_args: args.iter().map(|a| a.to_string()).collect(),
            ..SlurmConfig::default()
        }
        .validate_fields()
    }

    #[test]
    fn sbatch_args_that_change_what_the_driver_follows_are_refused() {
        for bad in [
            vec!["--job-name=mine"],
            vec!["-Jmine"],
            vec!["-J", "mine"],
            vec!["--array=0-3"],
            vec!["-a", "1"],
            vec!["--clusters=other"],
            vec!["-M", "other"],
            vec!["--wrap=hostname"],
            vec!["--hold"],
            vec!["-H"],
            vec!["--output=x"],
            vec!["--exclusive=user", "script.sh"],
            vec!["extra.sh"],
        ] {
            let e = with_args(&bad).unwrap_err().to_string();
            assert!(e.contains("sbatch_args"), "{bad:?}: {e}");
        }
        for good in [
            vec!["--account=rl", "--mem=8G"],
            vec!["--mem", "8G", "--qos=normal"],
            vec!["-A", "rl", "-p", "short"],
        ] {
            assert!(with_args(&good).is_ok(), "{good:?}");
        }
    }
}

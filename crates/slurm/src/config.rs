//! `executor = { type = "slurm", ... }`: what is submitted, checked once before a tune starts.

use gadrl_core::{ConfigError, Executor, ExecutorConfig, ExecutorContext, ExecutorError};
use serde::{Deserialize, Serialize};

use crate::commands::{self, Command};
use crate::program::task_program;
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
    /// that would change what the driver follows are refused, read as sbatch reads them
    /// (abbreviations such as `--job-n`, bundled short options such as `-vJx`):
    /// `-J`/`--job-name`, `-a`/`--array`, `-M`/`--clusters`/`--cluster`, `--wrap`,
    /// `-H`/`--hold`, `--parsable`, `-o`/`--output`, `--`, and arguments that are not options
    /// (a script or its arguments).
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
        // Read as sbatch reads them (getopt_long): a value may follow its option as the
        // next argument (`"--mem", "8G"`).
        let args = &self.sbatch_args;
        let mut i = 0;
        while i < args.len() {
            let arg = &args[i];
            let refused = |why: String| {
                ConfigError::new(
                    "sbatch_args",
                    format!("argument {i} ({arg:?}) is not allowed: {why}"),
                )
            };
            match read_sbatch_arg(arg).map_err(refused)? {
                Takes::Nothing => {}
                Takes::Next if i + 1 < args.len() => i += 1,
                Takes::Next => {
                    return Err(refused(
                        "it takes a value and none follows it (sbatch would take the driver's \
                         script for it)"
                            .into(),
                    ))
                }
                Takes::Unknown => {
                    if args.get(i + 1).is_some_and(|next| !next.starts_with('-')) {
                        i += 1;
                    }
                }
            }
            i += 1;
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

/// Whether an sbatch option takes a value (getopt's `has_arg`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Arg {
    No,
    Required,
    /// Only attached: `--name=value`, `-kvalue`.
    Optional,
}

/// sbatch's long options (Slurm's `src/common/slurm_opt.c`, those sbatch takes), so that an
/// abbreviation is read as sbatch's getopt_long reads it: an exact name, else any prefix.
const SBATCH_LONG: [(&str, Arg); 120] = [
    ("account", Arg::Required),
    ("acctg-freq", Arg::Required),
    ("array", Arg::Required),
    ("autocomplete", Arg::Required),
    ("batch", Arg::Required),
    ("bb", Arg::Required),
    ("bbf", Arg::Required),
    ("begin", Arg::Required),
    ("chdir", Arg::Required),
    ("cluster", Arg::Required),
    ("cluster-constraint", Arg::Required),
    ("clusters", Arg::Required),
    ("comment", Arg::Required),
    ("consolidate-segments", Arg::No),
    ("constraint", Arg::Required),
    ("container", Arg::Required),
    ("container-id", Arg::Required),
    ("context", Arg::Required),
    ("contiguous", Arg::No),
    ("core-spec", Arg::Required),
    ("cores-per-socket", Arg::Required),
    ("cpu-freq", Arg::Required),
    ("cpus-per-gpu", Arg::Required),
    ("cpus-per-task", Arg::Required),
    ("deadline", Arg::Required),
    ("delay-boot", Arg::Required),
    ("dependency", Arg::Required),
    ("distribution", Arg::Required),
    ("error", Arg::Required),
    ("exclude", Arg::Required),
    ("exclusive", Arg::Optional),
    ("export", Arg::Required),
    ("export-file", Arg::Required),
    ("external", Arg::No),
    ("extra", Arg::Required),
    ("extra-node-info", Arg::Required),
    ("get-user-env", Arg::No),
    ("gid", Arg::Required),
    ("gpu-bind", Arg::Required),
    ("gpu-freq", Arg::Required),
    ("gpus", Arg::Required),
    ("gpus-per-node", Arg::Required),
    ("gpus-per-socket", Arg::Required),
    ("gpus-per-task", Arg::Required),
    ("gres", Arg::Required),
    ("gres-flags", Arg::Required),
    ("help", Arg::No),
    ("hint", Arg::Required),
    ("hold", Arg::No),
    ("ignore-pbs", Arg::No),
    ("input", Arg::Required),
    ("job-name", Arg::Required),
    ("kill-on-invalid-dep", Arg::Required),
    ("licenses", Arg::Required),
    ("mail-type", Arg::Required),
    ("mail-user", Arg::Required),
    ("mcs-label", Arg::Required),
    ("mem", Arg::Required),
    ("mem-bind", Arg::Required),
    ("mem-per-cpu", Arg::Required),
    ("mem-per-gpu", Arg::Required),
    ("mem-update", Arg::Required),
    ("mincpus", Arg::Required),
    ("network", Arg::Required),
    ("nice", Arg::Optional),
    ("no-kill", Arg::Optional),
    ("no-requeue", Arg::No),
    ("nodefile", Arg::Required),
    ("nodelist", Arg::Required),
    ("nodes", Arg::Required),
    ("ntasks", Arg::Required),
    ("ntasks-per-core", Arg::Required),
    ("ntasks-per-gpu", Arg::Required),
    ("ntasks-per-node", Arg::Required),
    ("ntasks-per-socket", Arg::Required),
    ("ntasks-per-tres", Arg::Required),
    ("oom-kill-step", Arg::Optional),
    ("open-mode", Arg::Required),
    ("output", Arg::Required),
    ("overcommit", Arg::No),
    ("oversubscribe", Arg::No),
    ("parsable", Arg::No),
    ("partition", Arg::Required),
    ("prefer", Arg::Required),
    ("priority", Arg::Required),
    ("profile", Arg::Required),
    ("propagate", Arg::Optional),
    ("qos", Arg::Required),
    ("quiet", Arg::No),
    ("reboot", Arg::No),
    ("requeue", Arg::Optional),
    ("reservation", Arg::Required),
    ("resources", Arg::Required),
    ("resv-ports", Arg::Optional),
    ("runtime", Arg::Required),
    ("segment", Arg::Required),
    ("signal", Arg::Required),
    ("sockets-per-node", Arg::Required),
    ("spread-job", Arg::No),
    ("spread-segments", Arg::No),
    ("stepmgr", Arg::No),
    ("switches", Arg::Required),
    ("tasks-per-node", Arg::Required),
    ("test-only", Arg::No),
    ("thread-spec", Arg::Required),
    ("threads-per-core", Arg::Required),
    ("time", Arg::Required),
    ("time-min", Arg::Required),
    ("tmp", Arg::Required),
    ("tres-bind", Arg::Required),
    ("tres-per-task", Arg::Required),
    ("uid", Arg::Required),
    ("usage", Arg::No),
    ("use-min-nodes", Arg::No),
    ("verbose", Arg::No),
    ("version", Arg::No),
    ("wait", Arg::No),
    ("wait-all-nodes", Arg::Required),
    ("wckey", Arg::Required),
    ("wrap", Arg::Required),
];

/// sbatch's short options.
const SBATCH_SHORT: [(char, Arg); 34] = [
    ('A', Arg::Required),
    ('B', Arg::Required),
    ('C', Arg::Required),
    ('D', Arg::Required),
    ('F', Arg::Required),
    ('G', Arg::Required),
    ('H', Arg::No),
    ('J', Arg::Required),
    ('L', Arg::Required),
    ('M', Arg::Required),
    ('N', Arg::Required),
    ('O', Arg::No),
    ('Q', Arg::No),
    ('S', Arg::Required),
    ('V', Arg::No),
    ('W', Arg::No),
    ('a', Arg::Required),
    ('b', Arg::Required),
    ('c', Arg::Required),
    ('d', Arg::Required),
    ('e', Arg::Required),
    ('h', Arg::No),
    ('i', Arg::Required),
    ('k', Arg::Optional),
    ('m', Arg::Required),
    ('n', Arg::Required),
    ('o', Arg::Required),
    ('p', Arg::Required),
    ('q', Arg::Required),
    ('s', Arg::No),
    ('t', Arg::Required),
    ('v', Arg::No),
    ('w', Arg::Required),
    ('x', Arg::Required),
];

/// Options that would change what the driver follows, with why.
const REFUSED: [(&str, &str); 8] = [
    ("job-name", "the driver names its jobs to find them again"),
    ("array", "the driver sizes its own arrays"),
    (
        "clusters",
        "the driver follows jobs on the cluster it runs on",
    ),
    (
        "cluster",
        "the driver follows jobs on the cluster it runs on",
    ),
    ("wrap", "the driver submits its own batch script"),
    ("hold", "a held job would wait for ever"),
    ("parsable", "the driver sets it"),
    (
        "output",
        "the driver reads each task's output from its own place",
    ),
];

/// The short forms of options in [`REFUSED`].
const REFUSED_SHORT: [(char, &str); 5] = [
    ('J', "job-name"),
    ('a', "array"),
    ('M', "clusters"),
    ('H', "hold"),
    ('o', "output"),
];

fn refused_long(name: &str) -> Option<&'static str> {
    REFUSED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, why)| *why)
}

/// What follows an sbatch argument as its value.
#[derive(Debug, PartialEq, Eq)]
enum Takes {
    /// Nothing: the next argument is another option.
    Nothing,
    /// The next argument.
    Next,
    /// An option sbatch does not know (or an ambiguous abbreviation, which sbatch refuses):
    /// the next argument if it does not start with `-`.
    Unknown,
}

/// Reads one of `sbatch_args` as sbatch would; why it may not be there, if it may not.
/// `--name` is the long option of that name, else the long option(s) it is a prefix of: it is
/// refused when any of these is refused (sbatch takes the abbreviation for its only
/// completion, or refuses it as ambiguous). `-xyz` is short options bundled, the first one
/// taking a value ending the bundle (`-vJname`).
fn read_sbatch_arg(arg: &str) -> Result<Takes, String> {
    if arg == "--" {
        return Err(
            "`--` ends sbatch's options: what follows would be taken for the batch script".into(),
        );
    }
    if let Some(long) = arg.strip_prefix("--") {
        let (name, value) = match long.split_once('=') {
            Some((name, value)) => (name, Some(value)),
            None => (long, None),
        };
        let candidates: Vec<(&str, Arg)> = match SBATCH_LONG.iter().find(|(n, _)| *n == name) {
            Some(exact) => vec![*exact],
            None => SBATCH_LONG
                .iter()
                .filter(|(n, _)| n.starts_with(name))
                .copied()
                .collect(),
        };
        let refused: Vec<(&str, &str)> = candidates
            .iter()
            .filter_map(|(n, _)| refused_long(n).map(|why| (*n, why)))
            .collect();
        if let Some((full, why)) = refused.first() {
            return Err(if *full == name {
                (*why).to_string()
            } else if candidates.len() == 1 {
                format!(
                    "`--{name}` abbreviates `--{full}` (sbatch takes any unambiguous prefix): \
                     {why}"
                )
            } else {
                let all: Vec<String> = refused.iter().map(|(n, _)| format!("`--{n}`")).collect();
                format!(
                    "`--{name}` may abbreviate {} (sbatch takes any unambiguous prefix): {why}",
                    all.join(", ")
                )
            });
        }
        return Ok(match (candidates.as_slice(), value) {
            (_, Some(_)) => Takes::Nothing,
            ([(_, Arg::Required)], None) => Takes::Next,
            ([_], None) => Takes::Nothing,
            _ => Takes::Unknown,
        });
    }
    if let Some(shorts) = arg.strip_prefix('-').filter(|s| !s.is_empty()) {
        for (at, c) in shorts.char_indices() {
            if let Some((_, long)) = REFUSED_SHORT.iter().find(|(s, _)| *s == c) {
                let why = refused_long(long).unwrap_or_default();
                return Err(if shorts.len() == 1 {
                    format!("`-{c}` is `--{long}`: {why}")
                } else {
                    format!("`{arg}` holds `-{c}` (`--{long}`): {why}")
                });
            }
            match SBATCH_SHORT.iter().find(|(s, _)| *s == c) {
                Some((_, Arg::No)) => {}
                Some((_, Arg::Optional)) => return Ok(Takes::Nothing),
                Some((_, Arg::Required)) if at + c.len_utf8() < shorts.len() => {
                    return Ok(Takes::Nothing)
                }
                Some((_, Arg::Required)) => return Ok(Takes::Next),
                None => return Ok(Takes::Unknown),
            }
        }
        return Ok(Takes::Nothing);
    }
    Err(
        "a script or its arguments (write options as `--name=value`): the driver submits its own \
         script"
            .into(),
    )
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
        // The array tasks run the gadrl program: found now, before anything is written.
        let current = std::env::current_exe()
            .map_err(|e| ConfigError::new("type", format!("cannot find this program: {e}")))?;
        task_program(&current).map_err(|e| ConfigError::new("type", e.to_string()))?;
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

    /// Before, only exact names were refused: sbatch's getopt_long takes `--clu=other` for
    /// `--clusters=other`, `--job-n=x` for `--job-name=x`, and so on.
    #[test]
    fn abbreviations_and_bundles_of_refused_options_are_refused_naming_the_option() {
        for (bad, named) in [
            (vec!["--clu=other"], "`--clusters`"),
            (vec!["--cluster=other"], "the cluster it runs on"),
            (vec!["--clusters", "other"], "the cluster it runs on"),
            (vec!["--job-n=x"], "`--job-name`"),
            (vec!["--j", "x"], "`--job-name`"),
            (vec!["--arr=0-3"], "`--array`"),
            (vec!["--out=x"], "`--output`"),
            (vec!["--outp", "x"], "`--output`"),
            (vec!["--hol"], "`--hold`"),
            (vec!["--pars"], "`--parsable`"),
            (vec!["--wr=hostname"], "`--wrap`"),
            (vec!["--c=4"], "`--cluster`"),
            (vec!["-vJx"], "`-J` (`--job-name`)"),
            (vec!["-QH"], "`--hold`"),
            (vec!["-vo", "x"], "`--output`"),
            (vec!["--"], "batch script"),
            // A value taken for an option that takes none: the script, as sbatch reads it.
            (vec!["--quiet", "extra.sh"], "a script"),
            (vec!["--mem"], "none follows"),
        ] {
            let e = with_args(&bad).unwrap_err().to_string();
            assert!(
                e.contains("sbatch_args") && e.contains(named),
                "{bad:?}: {e}"
            );
        }
        for good in [
            // Exact names, prefixes of options that are not refused, values that look like
            // refused options.
            vec!["--mem=8G", "--mem-per-cpu=2G"],
            vec!["--part=debug", "--acc", "rl"],
            vec!["--cluster-c=fast", "--cpus-per-gpu=2"],
            vec!["--comment", "--job-name", "-p", "debug"],
            vec!["-pdebug", "-c4", "-kH"],
            vec!["--exclusive", "--nice"],
            vec!["--some-newer-option", "value"],
        ] {
            assert!(with_args(&good).is_ok(), "{good:?}: {:?}", with_args(&good));
        }
    }
}

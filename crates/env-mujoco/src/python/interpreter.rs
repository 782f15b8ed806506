//! The Python interpreter a task names, run as a program (no pyo3, in every build): which one,
//! the pinned packages it must have and the check of them, for both bridges (the native one
//! finds MuJoCo's library and Gymnasium's models through that interpreter's packages).

use std::collections::HashMap;
use std::process::Command;
use std::sync::Mutex;

/// The pinned packages, as `(import name, distribution, version)`.
pub const PINNED: [(&str, &str, &str); 3] = [
    ("gymnasium", "gymnasium", "1.4.0"),
    ("gymnasium_robotics", "gymnasium-robotics", "1.4.2"),
    ("mujoco", "mujoco", "3.11.0"),
];

/// The environment variable that names the interpreter (default `python3`).
pub const PYTHON_ENV: &str = "GADRL_PYTHON";

/// The install line for `python`.
pub fn install_line(python: &str) -> String {
    let pins: Vec<String> = PINNED
        .iter()
        .map(|(_, d, v)| format!("\"{d}=={v}\""))
        .collect();
    format!("{python} -m pip install {}", pins.join(" "))
}

/// The interpreter to use: `explicit`, else `$GADRL_PYTHON`, else `python3`.
pub fn interpreter(explicit: Option<&str>) -> String {
    explicit
        .map(str::to_string)
        .or_else(|| std::env::var(PYTHON_ENV).ok().filter(|s| !s.is_empty()))
        .unwrap_or_else(|| "python3".to_string())
}

/// What `python -c code args…` prints on standard output, or why it could not run.
pub(crate) fn run(python: &str, code: &str, args: &[&str]) -> Result<Vec<u8>, String> {
    let out = Command::new(python)
        .arg("-c")
        .arg(code)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run the Python interpreter `{python}` ({e}); name another with ${PYTHON_ENV} or the task's `python` field"))?;
    if !out.status.success() {
        return Err(format!(
            "`{python}` failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(out.stdout)
}

/// Checks every pinned package in `python`, `version_of(module)` importing it and giving its
/// `__version__` (`unknown` for none) or why the import failed; the first package missing or
/// of another version is the error, with the install line.
pub(crate) fn check_versions(
    python: &str,
    mut version_of: impl FnMut(&str) -> Result<String, String>,
) -> Result<(), String> {
    let fix = install_line(python);
    for (module, dist, version) in PINNED {
        let found = version_of(module).map_err(|e| {
            format!("the MuJoCo backend needs the Python package {dist}=={version} in `{python}` ({e}); install it with: {fix}")
        })?;
        if found != version {
            return Err(format!(
                "the MuJoCo backend needs {dist}=={version}, `{python}` has {found}; install the pinned versions with: {fix}"
            ));
        }
    }
    Ok(())
}

/// Passes what the packages printed on import on to standard error, without the notice
/// gymnasium-robotics prints about its Adroit tasks (which gadrl does not use) into every
/// run's output.
pub(crate) fn pass_on_import_output(printed: &str) {
    for line in printed.lines().filter(|l| !l.contains("AdroitHand")) {
        eprintln!("{line}");
    }
}

/// Imports the modules named as arguments, what they print caught, and prints as JSON what
/// was printed and each module's version or import error (up to the first that fails).
const IMPORT_PINS: &str = r#"
import importlib, io, json, sys
caught = io.StringIO()
sys.stdout = sys.stderr = caught
found = {}
for module in sys.argv[1:]:
    try:
        v = getattr(importlib.import_module(module), "__version__", None)
        found[module] = [True, v if isinstance(v, str) else "unknown"]
    except BaseException as e:
        found[module] = [False, f"{type(e).__name__}: {e}"]
        break
sys.stdout, sys.stderr = sys.__stdout__, sys.__stderr__
print(json.dumps({"printed": caught.getvalue(), "found": found}))
"#;

/// What [`IMPORT_PINS`] reports.
#[derive(serde::Deserialize)]
struct Imported {
    printed: String,
    /// Per module: imported, and its version or the import error.
    found: HashMap<String, (bool, String)>,
}

/// The pinned packages checked by running `python` (not the embedded interpreter: the native
/// bridge's check, as strict as the Python bridge's), once per process and interpreter; what
/// they print on import is passed on as the Python bridge passes it on.
pub(crate) fn check_packages(python: &str) -> Result<(), String> {
    static CHECKED: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let mut checked = CHECKED.lock().unwrap_or_else(|p| p.into_inner());
    if checked.iter().any(|p| p == python) {
        return Ok(());
    }
    let modules: Vec<&str> = PINNED.iter().map(|(m, _, _)| *m).collect();
    let stdout = run(python, IMPORT_PINS, &modules)?;
    // The report is the last line: a package may print past `sys.stdout` on import.
    let stdout = String::from_utf8_lossy(&stdout);
    let report = stdout.trim_end().lines().last().unwrap_or("");
    let imported: Imported = serde_json::from_str(report)
        .map_err(|e| format!("`{python}` printed no report of its packages: {e}"))?;
    check_versions(python, |module| match imported.found.get(module) {
        Some((true, version)) => Ok(version.clone()),
        Some((false, error)) => Err(error.clone()),
        None => Err("not imported".into()),
    })?;
    pass_on_import_output(&imported.printed);
    checked.push(python.to_string());
    Ok(())
}

//! MuJoCo's C library, loaded at run time from the installed `mujoco` wheel (the pinned
//! version, the one whose headers [`super::layout`] was generated from), or from
//! `$GADRL_MUJOCO_LIB`, its version and `mjtNum` checked, and gadrl's error and warning
//! handlers installed in it (see `handlers.rs`).

use std::ffi::{c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicPtr, Ordering};
use std::sync::OnceLock;

use super::{handlers, layout};

/// Names a MuJoCo library file for the native backend instead of the wheel's.
pub const LIBRARY_ENV: &str = "GADRL_MUJOCO_LIB";

/// Why the native backend cannot run.
#[derive(Debug, Clone, thiserror::Error)]
pub enum NativeError {
    /// The library could not be found or loaded.
    #[error("MuJoCo's C library: {0}")]
    Library(String),
    /// The library is another MuJoCo version than the one gadrl's layout was generated for.
    #[error(
        "MuJoCo's C library at {path} is version {found}, gadrl's native backend is built for \
         {expected}: install the pinned wheel (`python3 -m pip install -r \
         python/requirements-mujoco.txt`), or point ${LIBRARY_ENV} at a libmujoco of {expected}"
    )]
    Version {
        /// The library file.
        path: String,
        /// Its `mj_version()`.
        found: String,
        /// The headers' version.
        expected: String,
    },
    /// The library is built with another `mjtNum` than the layout's (doubles).
    #[error(
        "MuJoCo's C library at {path} has {found}-byte mjtNums, gadrl's native backend is \
         built for {expected}-byte ones (MuJoCo built with doubles): install the pinned wheel \
         (`python3 -m pip install -r python/requirements-mujoco.txt`), or point \
         ${LIBRARY_ENV} at a libmujoco built with doubles"
    )]
    Abi {
        /// The library file.
        path: String,
        /// `sizeof(mjtNum)` measured in the library.
        found: usize,
        /// The headers' `sizeof(mjtNum)`.
        expected: usize,
    },
    /// A model could not be loaded.
    #[error("MuJoCo could not load {path}: {message}")]
    Model {
        /// The model file.
        path: String,
        /// MuJoCo's message.
        message: String,
    },
    /// MuJoCo raised a fatal error (`mju_error`) in a call, e.g. an allocation that failed or
    /// its stack overflowing in a step.
    #[error("MuJoCo's {call} failed: {message}")]
    Mujoco {
        /// The MuJoCo function called.
        call: &'static str,
        /// MuJoCo's message.
        message: String,
    },
    /// A simulation state left inconsistent by an earlier MuJoCo error, used before a reset.
    #[error("the simulation state is invalid after MuJoCo's error in {call}: reset it first")]
    NeedsReset {
        /// The call that failed.
        call: &'static str,
    },
    /// An object index past the model's objects of that kind.
    #[error("{kind} index {index} is out of range: the model has {count}")]
    Index {
        /// The kind of object (`site`, ...).
        kind: &'static str,
        /// The index given.
        index: usize,
        /// How many the model has.
        count: usize,
    },
}

// "C-unwind": a MuJoCo error unwinds out of these calls from gadrl's error handler (see
// handlers.rs); through a plain "C" function that would be undefined behaviour.
type LoadXml =
    unsafe extern "C-unwind" fn(*const c_char, *const c_void, *mut c_char, c_int) -> *mut c_void;
pub(crate) type ModelData = unsafe extern "C-unwind" fn(*const c_void, *mut c_void);
type MakeData = unsafe extern "C-unwind" fn(*const c_void) -> *mut c_void;
type Delete = unsafe extern "C-unwind" fn(*mut c_void);
type Name2Id = unsafe extern "C-unwind" fn(*const c_void, c_int, *const c_char) -> c_int;
type Version = unsafe extern "C-unwind" fn() -> c_int;
type Zero = unsafe extern "C-unwind" fn(*mut c_void, c_int);
type ObjectVelocity =
    unsafe extern "C-unwind" fn(*const c_void, *const c_void, c_int, c_int, *mut f64, c_int);
type JacSite = unsafe extern "C-unwind" fn(*const c_void, *const c_void, *mut f64, *mut f64, c_int);
/// The address of one of MuJoCo's global `void (*)(const char*)` handler variables.
type HandlerVar = *mut *mut c_void;

/// The functions of the library gadrl calls.
pub struct Library {
    /// Where it was loaded from.
    pub path: PathBuf,
    pub(crate) load_xml: LoadXml,
    pub(crate) delete_model: Delete,
    pub(crate) make_data: MakeData,
    pub(crate) delete_data: Delete,
    pub(crate) step: ModelData,
    pub(crate) forward: ModelData,
    pub(crate) reset_data: ModelData,
    pub(crate) name2id: Name2Id,
    pub(crate) jac_site: JacSite,
    pub(crate) object_velocity: ObjectVelocity,
    // Kept loaded for as long as the function pointers are used (the process).
    _library: libloading::Library,
}

/// `3011000` as `3.11.0`.
fn version_text(v: i32) -> String {
    format!("{}.{}.{}", v / 1_000_000, v / 1_000 % 1_000, v % 1_000)
}

/// The directory of the Python package `module` the interpreter `python` imports (asked once
/// per lookup, never per step).
pub(crate) fn package_dir(python: &str, module: &str) -> Result<PathBuf, NativeError> {
    let code = format!("import {module}, os; print(os.path.dirname({module}.__file__))");
    let out = std::process::Command::new(python)
        .args(["-c", &code])
        .output()
        .map_err(|e| {
            NativeError::Library(format!(
                "cannot run {python} to find the {module} package ({e}); install it \
                 (`python3 -m pip install -r python/requirements-mujoco.txt`) or set \
                 ${LIBRARY_ENV}"
            ))
        })?;
    if !out.status.success() {
        return Err(NativeError::Library(format!(
            "{python} cannot import {module} ({}): install the pinned packages with `{python} \
             -m pip install -r python/requirements-mujoco.txt`, or set ${LIBRARY_ENV}",
            String::from_utf8_lossy(&out.stderr)
                .trim()
                .lines()
                .last()
                .unwrap_or("")
        )));
    }
    Ok(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

/// The library file of the `mujoco` package the interpreter `python` imports.
fn wheel_library(python: &str) -> Result<PathBuf, NativeError> {
    let dir = package_dir(python, "mujoco")?;
    let entries = std::fs::read_dir(&dir)
        .map_err(|e| NativeError::Library(format!("reading {}: {e}", dir.display())))?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("libmujoco.so") || n.starts_with("libmujoco."))
        })
        .collect();
    found.sort();
    found.pop().ok_or_else(|| {
        NativeError::Library(format!(
            "the mujoco package at {} holds no libmujoco",
            dir.display()
        ))
    })
}

impl Library {
    /// Loads the library file at `path` and checks its version.
    pub fn open(path: &Path) -> Result<Self, NativeError> {
        let shown = path.display().to_string();
        // SAFETY: loading MuJoCo runs no initialisation with preconditions of ours.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| NativeError::Library(format!("cannot load {shown}: {e}")))?;
        macro_rules! symbol {
            ($name:literal, $ty:ty) => {{
                // SAFETY: the symbol's type is the one mujoco.h declares for it.
                let f: libloading::Symbol<$ty> = unsafe { library.get($name) }.map_err(|e| {
                    NativeError::Library(format!("{shown} is not MuJoCo's library: {e}"))
                })?;
                *f
            }};
        }
        let version: Version = symbol!(b"mj_version\0", Version);
        // SAFETY: mj_version takes nothing and returns an int.
        let found = unsafe { version() };
        // Struct layouts change between minor versions: the headers' version exactly.
        if found != layout::VERSION_HEADER {
            return Err(NativeError::Version {
                path: shown,
                found: version_text(found),
                expected: version_text(layout::VERSION_HEADER),
            });
        }
        // The same version can be built with floats (mjUSESINGLE): measure sizeof(mjtNum) as
        // the bytes `mju_zero` clears for one value.
        let zero: Zero = symbol!(b"mju_zero\0", Zero);
        let mut probe = [u64::MAX; 2];
        // SAFETY: room for two doubles (16 bytes, 8-aligned), more than one mjtNum of any build.
        unsafe { zero(probe.as_mut_ptr().cast(), 1) };
        let bytes: Vec<u8> = probe.iter().flat_map(|w| w.to_ne_bytes()).collect();
        let mjtnum = bytes.iter().take_while(|&&b| b == 0).count();
        if mjtnum != layout::MJTNUM_SIZE {
            return Err(NativeError::Abi {
                path: shown,
                found: mjtnum,
                expected: layout::MJTNUM_SIZE,
            });
        }
        let on_error: HandlerVar = symbol!(b"mju_user_error\0", HandlerVar);
        let on_warning: HandlerVar = symbol!(b"mju_user_warning\0", HandlerVar);
        let opened = Self {
            load_xml: symbol!(b"mj_loadXML\0", LoadXml),
            delete_model: symbol!(b"mj_deleteModel\0", Delete),
            make_data: symbol!(b"mj_makeData\0", MakeData),
            delete_data: symbol!(b"mj_deleteData\0", Delete),
            step: symbol!(b"mj_step\0", ModelData),
            forward: symbol!(b"mj_forward\0", ModelData),
            reset_data: symbol!(b"mj_resetData\0", ModelData),
            name2id: symbol!(b"mj_name2id\0", Name2Id),
            jac_site: symbol!(b"mj_jacSite\0", JacSite),
            object_velocity: symbol!(b"mj_objectVelocity\0", ObjectVelocity),
            path: path.to_path_buf(),
            _library: library,
        };
        let installs = [
            (on_error, handlers::on_error as *const () as *mut c_void),
            (on_warning, handlers::on_warning as *const () as *mut c_void),
        ];
        for (var, handler) in installs {
            // SAFETY: `var` is the address of one of MuJoCo's global `void (*)(const
            // char*)` variables (pointer-sized and aligned), which lives as long as the
            // library; the handler has that signature. The store is atomic on our side:
            // MuJoCo reads the variable only when it reports an error or a warning.
            unsafe { AtomicPtr::from_ptr(var) }.store(handler, Ordering::SeqCst);
        }
        Ok(opened)
    }

    /// The process's library: `$GADRL_MUJOCO_LIB`, else the `mujoco` wheel of the interpreter
    /// `python` (the backend's, `$GADRL_PYTHON` or `python3`), loaded once.
    pub fn get(python: &str) -> Result<&'static Library, NativeError> {
        static LIBRARY: OnceLock<Result<Library, NativeError>> = OnceLock::new();
        LIBRARY
            .get_or_init(|| {
                let path = match std::env::var_os(LIBRARY_ENV) {
                    Some(p) if !p.is_empty() => PathBuf::from(p),
                    _ => wheel_library(python)?,
                };
                Library::open(&path)
            })
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The process's library for an env on the native bridge: the pinned Python packages of
    /// the interpreter `python` checked (by running it, never embedding it), then
    /// [`Library::get`].
    pub(crate) fn for_env(python: &str) -> Result<&'static Library, gadrl_core::EnvError> {
        crate::python::check_packages(python).map_err(gadrl_core::EnvError::Backend)?;
        Library::get(python).map_err(|e| gadrl_core::EnvError::Backend(e.to_string()))
    }
}

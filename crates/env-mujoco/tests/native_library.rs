//! MuJoCo's C library from Rust (`gadrl_env_mujoco::native`): loaded from the pinned wheel,
//! stepping a Fetch model bit for bit as the Python bindings step it, and refusing a library
//! that is missing, not MuJoCo, or another version, with the fix named.

use std::path::{Path, PathBuf};
use std::process::Command;

use gadrl_env_mujoco::native::{Data, Library, Model, NativeError};
use gadrl_env_mujoco::python::interpreter;

fn library() -> &'static Library {
    Library::get(&interpreter(None)).expect("the pinned mujoco wheel is installed")
}

/// Runs `code` in the backend's interpreter and returns its standard output.
fn python(code: &str) -> String {
    let out = Command::new(interpreter(None))
        .args(["-c", code])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// gymnasium-robotics' FetchReach model, from the installed package.
fn reach_xml() -> PathBuf {
    let path = python(
        "import gymnasium_robotics, os; print(os.path.join(os.path.dirname(\
         gymnasium_robotics.__file__), 'envs', 'assets', 'fetch', 'reach.xml'))",
    );
    let path = PathBuf::from(path.trim());
    assert!(path.exists(), "{}", path.display());
    path
}

/// The mocap target moved by a fixed sweep, 20 physics steps per move (the Fetch envs'
/// substeps): the qpos after each move, as the bit patterns of the doubles.
fn native_run(path: &Path, moves: usize) -> Vec<Vec<u64>> {
    let model = std::sync::Arc::new(Model::from_xml(library(), path).unwrap());
    let mut data = Data::new(model).unwrap();
    data.forward().unwrap();
    let mut out = Vec::new();
    for k in 0..moves {
        let x = (k as f64 * 0.37).sin();
        let pos = data.mocap_pos_mut();
        pos[0] += 0.01 * x;
        pos[1] -= 0.01 * x;
        pos[2] += 0.005 * x;
        for _ in 0..20 {
            data.step().unwrap();
        }
        out.push(data.qpos().iter().map(|v| v.to_bits()).collect());
    }
    out
}

#[test]
fn the_native_library_steps_a_fetch_model_exactly_as_the_python_bindings_do() {
    let path = reach_xml();
    let moves = 40;
    let native = native_run(&path, moves);
    let script = format!(
        r#"
import math, mujoco, struct
m = mujoco.MjModel.from_xml_path({path:?})
d = mujoco.MjData(m)
mujoco.mj_forward(m, d)
for k in range({moves}):
    x = math.sin(k * 0.37)
    d.mocap_pos[0][0] += 0.01 * x
    d.mocap_pos[0][1] -= 0.01 * x
    d.mocap_pos[0][2] += 0.005 * x
    for _ in range(20):
        mujoco.mj_step(m, d)
    print(" ".join(str(struct.unpack("<Q", struct.pack("<d", v))[0]) for v in d.qpos))
"#,
        path = path.display().to_string()
    );
    let python: Vec<Vec<u64>> = python(&script)
        .lines()
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(python.len(), moves);
    // The arm moved: the comparison is of a trajectory, not of a resting state.
    let first: Vec<f64> = native[0].iter().map(|b| f64::from_bits(*b)).collect();
    let last: Vec<f64> = native[moves - 1]
        .iter()
        .map(|b| f64::from_bits(*b))
        .collect();
    let moved = first
        .iter()
        .zip(&last)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "the arm did not move: {moved}");
    for (k, (n, p)) in native.iter().zip(&python).enumerate() {
        assert_eq!(n, p, "qpos differs after move {k}");
    }
}

#[test]
fn the_model_reports_its_sizes_and_names() {
    let model = Model::from_xml(library(), &reach_xml()).unwrap();
    let python = python(&format!(
        "import mujoco; m = mujoco.MjModel.from_xml_path({:?}); \
         print(m.nq, m.nv, m.nu, m.nbody, m.nmocap, m.nsite, repr(m.opt.timestep), \
         mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, 'robot0:grip'))",
        reach_xml().display().to_string()
    ));
    let native = format!(
        "{} {} {} {} {} {} {:?} {}",
        model.nq(),
        model.nv(),
        model.nu(),
        model.nbody(),
        model.nmocap(),
        model.nsite(),
        model.timestep(),
        model.site("robot0:grip").map_or(-1, |i| i as i64)
    );
    assert_eq!(native, python.trim());
    assert!(model.body("no such body").is_none());
    let model = std::sync::Arc::new(model);
    let data = Data::new(model.clone()).unwrap();
    assert_eq!(data.site_xpos().len(), 3 * model.nsite());
    assert_eq!(data.time(), 0.0);
}

/// `source` compiled into the shared library `dir/name` (with the C compiler the Rust
/// toolchain links with).
fn shared_library(dir: &std::path::Path, name: &str, source: &str) -> std::path::PathBuf {
    let c = dir.join(format!("{name}.c"));
    std::fs::write(&c, source).unwrap();
    let so = dir.join(name);
    let built = Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&so)
        .arg(&c)
        .status()
        .expect("a C compiler (the Rust toolchain's linker) is installed");
    assert!(built.success());
    so
}

#[test]
fn a_missing_foreign_or_other_version_library_is_a_clear_error() {
    let err = Library::open(Path::new("/no/such/libmujoco.so"))
        .err()
        .unwrap();
    assert!(matches!(err, NativeError::Library(_)), "{err}");
    // A shared library that is not MuJoCo's, and one that says it is another version.
    let dir = tempfile::tempdir().unwrap();
    for (name, source) in [
        ("libother.so", "int something_else(void) { return 1; }\n"),
        ("libfake.so", "int mj_version(void) { return 3012000; }\n"),
    ] {
        let so = shared_library(dir.path(), name, source);
        let err = Library::open(&so).err().unwrap();
        let text = err.to_string();
        match name {
            "libother.so" => assert!(text.contains("is not MuJoCo's library"), "{text}"),
            _ => {
                assert!(matches!(err, NativeError::Version { .. }), "{text}");
                assert!(
                    text.contains("version 3.12.0")
                        && text.contains("3.11.0")
                        && text.contains("requirements-mujoco.txt"),
                    "{text}"
                );
            }
        }
    }
    // A model MuJoCo cannot read is its error, with MuJoCo's message.
    let bad = dir.path().join("bad.xml");
    std::fs::write(&bad, "<mujoco><worldbody><body></mujoco>").unwrap();
    let err = Model::from_xml(library(), &bad).err().unwrap();
    assert!(matches!(err, NativeError::Model { .. }), "{err}");
}

/// A MuJoCo build whose `mjtNum` is `float` (`mjUSESINGLE`) but whose version is the pinned
/// one: every symbol gadrl resolves is there, and `mju_zero` clears 4 bytes a value.
#[test]
fn a_library_built_with_floats_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let source = "#include <string.h>\n\
        int mj_version(void) { return 3011000; }\n\
        void mju_zero(float* res, int n) { memset(res, 0, n * sizeof(float)); }\n\
        void* mju_user_error; void* mju_user_warning;\n\
        void mj_loadXML(void) {} void mj_deleteModel(void) {} void mj_makeData(void) {}\n\
        void mj_deleteData(void) {} void mj_step(void) {} void mj_forward(void) {}\n\
        void mj_resetData(void) {} void mj_name2id(void) {} void mj_jacSite(void) {}\n\
        void mj_objectVelocity(void) {}\n";
    let so = shared_library(dir.path(), "libfloat.so", source);
    let err = Library::open(&so).err().expect("a float build is refused");
    let text = err.to_string();
    assert!(
        matches!(
            err,
            NativeError::Abi {
                found: 4,
                expected: 8,
                ..
            }
        ),
        "{text}"
    );
    assert!(text.contains("4-byte mjtNums"), "{text}");
}

/// Runs this test binary's test `test` alone in a child process (with `GADRL_NATIVE_CHILD` set
/// to `role`) in the directory `dir`: for what must not touch the other tests' process (a
/// global allocator hook) or must look at a working directory of its own.
fn in_child(test: &str, role: &str, dir: &Path) -> std::process::Output {
    let out = Command::new(std::env::current_exe().unwrap())
        .args([test, "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD, role)
        .current_dir(dir)
        .output()
        .expect("the test binary runs");
    assert!(
        out.status.success(),
        "the child failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Set in the child processes [`in_child`] starts.
const CHILD: &str = "GADRL_NATIVE_CHILD";

/// Two free spheres resting on each other, one position coordinate set by the caller.
fn spheres(memory: &str) -> String {
    format!(
        "<mujoco><size memory=\"{memory}\"/><worldbody>\
         <body><freejoint/><geom size=\".1\"/></body>\
         <body pos=\"0 0 .1\"><freejoint/><geom size=\".1\"/></body>\
         </worldbody></mujoco>"
    )
}

/// MuJoCo's stack overflowing in `mj_step` (a model with a 4 KiB arena) is a fatal MuJoCo
/// error: it comes back as the step's error and this process lives on (without the handler,
/// MuJoCo calls `exit(1)` and the test binary ends). The state then refuses to step until it
/// is reset, and the library keeps working.
#[test]
fn a_mujoco_error_in_a_step_is_an_error_and_the_process_lives() {
    let model = std::sync::Arc::new(Model::from_xml_text(library(), &spheres("4K")).unwrap());
    let mut data = Data::new(model).unwrap();
    let err = data.step().expect_err("the stack overflows");
    match &err {
        NativeError::Mujoco { call, message } => {
            assert_eq!(*call, "mj_step");
            assert!(message.contains("stack overflow"), "{message}");
        }
        other => panic!("{other}"),
    }
    assert!(
        matches!(
            data.step(),
            Err(NativeError::NeedsReset { call: "mj_step" })
        ),
        "an inconsistent state is not stepped"
    );
    data.reset().unwrap();
    assert!(matches!(data.step(), Err(NativeError::Mujoco { .. })));
    // The library still works, on this thread and others.
    let roomy = std::sync::Arc::new(Model::from_xml_text(library(), &spheres("1M")).unwrap());
    let mut fine = Data::new(roomy.clone()).unwrap();
    fine.step().unwrap();
    std::thread::spawn(move || Data::new(roomy).unwrap().step().unwrap())
        .join()
        .unwrap();
    assert!(fine.time() > 0.0);
}

/// An allocation failing in `mj_makeData` (every `mju_malloc` refused, through MuJoCo's
/// allocator hook, in a child process of its own) is `mj_makeData`'s error, not the end of
/// the process; with allocation back, the same model makes data.
#[test]
fn a_failed_allocation_in_mj_make_data_is_an_error() {
    const TEST: &str = "a_failed_allocation_in_mj_make_data_is_an_error";
    if std::env::var_os(CHILD).is_none() {
        let dir = tempfile::tempdir().unwrap();
        let out = in_child(TEST, "make_data", dir.path());
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains("child: mj_makeData failed cleanly"),
            "{stdout}"
        );
        return;
    }
    unsafe extern "C" fn refuse(_: usize) -> *mut std::ffi::c_void {
        std::ptr::null_mut()
    }
    let lib = library();
    let model = std::sync::Arc::new(Model::from_xml_text(lib, &spheres("1M")).unwrap());
    // SAFETY: the process's own copy of the library (the same file, so the same globals).
    let raw = unsafe { libloading::Library::new(&lib.path) }.unwrap();
    // SAFETY: `mju_user_malloc` is MuJoCo's global `void* (*)(size_t)`; this child runs only
    // this test, on one thread.
    let hook: libloading::Symbol<
        *mut Option<unsafe extern "C" fn(usize) -> *mut std::ffi::c_void>,
    > = unsafe { raw.get(b"mju_user_malloc\0") }.unwrap();
    unsafe { **hook = Some(refuse) };
    let result = Data::new(model.clone());
    // SAFETY: as above.
    unsafe { **hook = None };
    match result {
        Err(NativeError::Mujoco { call, message }) => {
            assert_eq!(call, "mj_makeData");
            assert!(message.contains("allocate"), "{message}");
        }
        Err(other) => panic!("{other}"),
        Ok(_) => panic!("mj_makeData made data without memory"),
    }
    Data::new(model).unwrap().step().unwrap();
    println!("child: mj_makeData failed cleanly");
}

/// MuJoCo's warnings (a NaN position makes `mj_step` warn and reset) go to standard error,
/// and no `MUJOCO_LOG.TXT` appears in the working directory (a child's, a fresh directory).
#[test]
fn mujoco_warnings_go_to_standard_error_not_a_log_file() {
    const TEST: &str = "mujoco_warnings_go_to_standard_error_not_a_log_file";
    if std::env::var_os(CHILD).is_none() {
        let dir = tempfile::tempdir().unwrap();
        let out = in_child(TEST, "warning", dir.path());
        let written: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(written.is_empty(), "the child wrote {written:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("MuJoCo warning: Nan, Inf or huge value in QPOS"),
            "{stderr}"
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("child: warned"));
        return;
    }
    let model = std::sync::Arc::new(Model::from_xml_text(library(), &spheres("1M")).unwrap());
    let mut data = Data::new(model).unwrap();
    data.qpos_mut()[0] = f64::NAN;
    data.step().unwrap();
    assert!(data.qpos().iter().all(|v| v.is_finite()), "MuJoCo reset it");
    println!("child: warned");
}

/// A site index past the model's sites is an error, not an out-of-bounds read in MuJoCo.
#[test]
fn a_site_index_past_the_model_is_an_error() {
    let model = std::sync::Arc::new(Model::from_xml(library(), &reach_xml()).unwrap());
    let nsite = model.nsite();
    let mut data = Data::new(model.clone()).unwrap();
    data.forward().unwrap();
    let grip = model.site("robot0:grip").unwrap();
    assert_eq!(data.jac_site(grip).unwrap().0.len(), 3 * model.nv());
    data.site_velocity(grip, false).unwrap();
    for site in [nsite, nsite + 1, usize::MAX] {
        let err = data.jac_site(site).expect_err("refused");
        assert!(
            matches!(err, NativeError::Index { kind: "site", index, count } if index == site && count == nsite),
            "{err}"
        );
        let err = data.site_velocity(site, true).expect_err("refused");
        assert!(matches!(err, NativeError::Index { .. }), "{err}");
    }
}

/// NumPy's default generator reproduced: for 50 seeds (and seeds past 32 bits), the raw
/// 64-bit outputs and the `uniform` draws Gymnasium's Fetch resets make equal NumPy's, bit for
/// bit.
#[test]
fn numpy_random_matches_numpy_bit_for_bit() {
    use gadrl_env_mujoco::native::NumpyRandom;
    let seeds: Vec<u64> = (0..50).chain([2u64.pow(32) + 7, u64::MAX]).collect();
    let script = format!(
        r#"
import numpy as np, struct
for seed in {seeds:?}:
    g = np.random.default_rng(seed)
    raw = [int(v) for v in g.bit_generator.random_raw(3)]
    u = [struct.unpack("<Q", struct.pack("<d", v))[0] for v in g.uniform(-0.15, 0.15, size=3)]
    r = [struct.unpack("<Q", struct.pack("<d", g.random()))[0]]
    print(" ".join(str(v) for v in raw + u + r))
"#
    );
    let lines: Vec<String> = python(&script).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), seeds.len());
    for (seed, line) in seeds.iter().zip(&lines) {
        let mut g = NumpyRandom::new(*seed);
        let mut got: Vec<u64> = (0..3).map(|_| g.next_u64()).collect();
        got.extend((0..3).map(|_| g.uniform(-0.15, 0.15).to_bits()));
        got.push(g.random().to_bits());
        let want: Vec<u64> = line.split(' ').map(|v| v.parse().unwrap()).collect();
        assert_eq!(got, want, "seed {seed}");
    }
}
